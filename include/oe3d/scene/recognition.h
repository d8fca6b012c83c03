// Recognizing and teaching the objects of a segmented scene (Kasaei IROS 2019, section V-C:
// the system starts knowing nothing and answers Unknown; a person teaches categories with the
// objects of one scene; objects in scenes seen from other viewpoints are then recognized).
//
// Unknown objects: an answer is rejected when its object-category distance divided by the
// category's spread (the mean distance of its instances to their nearest other instance, as
// learning::Agent and RACE normalise it) exceeds a threshold. The agent does this when its
// AgentParams::unknown_threshold is set; UnknownRule applies another threshold to an agent
// created without one, with the same spreads.
//
// Threading: pure functions; UnknownRule is immutable after construction.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "oe3d/features/features.h"
#include "oe3d/learning/agent.h"
#include "oe3d/scene/segmentation.h"

namespace oe3d::scene {

// The features of every segmented object (objects[i] -> result[i]), computed in parallel over
// the objects with one thread each, so the result does not depend on `threads`. Objects too
// small for the pipeline get empty features (no keypoints).
std::vector<features::ViewFeatures> ObjectFeatures(const Segmentation& segmentation,
                                                   const features::FeatureParams& params,
                                                   int threads);

// One segmented object's features and the agent's answer for them.
struct ObjectAnswer {
    features::ViewFeatures features;    // empty (no keypoints) for an object too small
    learning::Recognition recognition;  // default (no ranking) for an object too small
};

// The features (`params`, normally agent.params().Extraction()) and agent.Recognize of every
// segmented object (objects[i] -> result[i]), in parallel over the objects with `threads`
// (0 = every core), one object's features and answer per task, largest objects first (the
// segmentation's order), so that one object's recognition overlaps another's features.
// Equal to ObjectFeatures followed by agent.Recognize per object, whatever `threads`.
std::vector<ObjectAnswer> RecognizeObjects(const Segmentation& segmentation,
                                           const learning::Agent& agent,
                                           const features::FeatureParams& params, int threads);

class UnknownRule {
  public:
    // The spreads of every category of `agent` (learning::Agent::CategorySpreads, on the scale
    // of its answers' distances, colour included). threshold 0 = off.
    UnknownRule(const learning::Agent& agent, double threshold);

    // The nearest category's distance over its spread (learning::NormalisedDistance: a
    // single-instance category takes the mean spread of the others); 0 when nothing is known
    // or no spread exists.
    double Normalised(const learning::Recognition& recognition) const;
    // `recognition` with its category set to learning::kUnknown when rejected.
    learning::Recognition Apply(learning::Recognition recognition) const;

    double threshold() const { return threshold_; }
    const std::map<std::string, double>& spreads() const { return spreads_; }

  private:
    double threshold_ = 0.0;
    std::map<std::string, double> spreads_;  // categories of two or more instances
    std::vector<std::string> names_;         // the agent's categories
    std::vector<double> all_spreads_;        // per names_ entry
};

// A teacher's labels for the objects of a scene: "0=mug,2=bowl" (object indices) or
// "320x240=mug" (the object whose image box contains that pixel, the smallest such box, else
// the box nearest to it; organized scenes only), mixed freely. Returns object index ->
// category. InvalidArgument for malformed text, an index out of range, a pixel position in
// an unorganized scene, or one object given two names.
std::map<int, std::string> ResolveLabels(std::string_view text, const Segmentation& segmentation);

}  // namespace oe3d::scene
