// Standard normal draws for the depth camera's noise (depth_camera.h): the ziggurat method
// (Marsaglia and Tsang, "The Ziggurat Method for Generating Random Variables", Journal of
// Statistical Software 5(8), 2000) in Doornik's form ("An Improved Ziggurat Method to Generate
// Normal Random Samples", 2005), 128 layers. Most draws take one 64-bit word of the Rng (7 bits
// pick the layer, 53 others the position in it) and a multiply; 1.2% go on to the layer's
// wedge or the tail beyond 3.44. A fixed sequence for a seed on every platform (the tables and
// the rare wedge and tail tests use exp, log and sqrt).
#pragma once

#include <cstdint>

#include "oe3d/core/random.h"

namespace oe3d::camera::detail {

class Gaussian {
  public:
    explicit Gaussian(std::uint64_t seed) : rng_(seed) {}

    // One N(0, 1) draw.
    double Next();
    // One uniform draw in [0, 1) from the same generator.
    double Uniform() { return rng_.Uniform(); }

  private:
    double Tail(bool negative);

    Rng rng_;
};

}  // namespace oe3d::camera::detail
