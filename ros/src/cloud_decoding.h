// PointCloud2 bytes to the library's cloud and back (C++20: the node's library side).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "cloud_message.h"
#include "oe3d/core/error.h"
#include "oe3d/io/point_cloud.h"

namespace oe3d::ros_node {

// A cloud the node cannot segment: problem() says why, what() in one line.
class BadCloud : public InvalidInput {
  public:
    BadCloud(CloudProblem problem, const std::string& reason)
        : InvalidInput(reason), problem_(problem) {}
    CloudProblem problem() const { return problem_; }

  private:
    CloudProblem problem_;
};

// The cloud `layout` and `data` hold (size bytes), as io::LoadCloud would read the same points
// from a PCD file: finite points only, with their colours and pixels (row * width + col),
// identity sensor pose. Throws BadCloud for every problem of CloudProblem but kNoTable.
io::PointCloud DecodeCloud(const CloudLayout& layout, const std::uint8_t* data, std::size_t size);

// An organized cloud in EncodeCloudFile's layout. InvalidInput when it is not organized or has
// no colours.
EncodedCloud EncodeCloud(const io::PointCloud& cloud);

}  // namespace oe3d::ros_node
