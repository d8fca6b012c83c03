// The 28 real views both PCL oracle tests (spin images and ESF) compare on: the object fixtures
// and the first view of every restaurant20 category, as paths under the data folder.
#pragma once

#include <string>
#include <vector>

namespace oe3d::features {

inline std::vector<std::string> OracleViews() {
    std::vector<std::string> views = {"fixtures/objects/milk.pcd",
                                      "fixtures/objects/milk_color.pcd",
                                      "fixtures/objects/good_bottle.pcd",
                                      "fixtures/objects/good_bowl.pcd",
                                      "fixtures/objects/good_plate.pcd",
                                      "fixtures/objects/good_vase.pcd",
                                      "fixtures/objects/wrgbd_apple_1_1_1.pcd",
                                      "fixtures/objects/wrgbd_banana_1_1_1.pcd"};
    for (const char* category :
         {"bowl",      "classicBowl", "soupbowl", "cup",   "mug",   "fatmug", "highmug",
          "flowermug", "mixmug",      "cocacola", "pepsi", "fanta", "sprite", "juice",
          "milk",      "yogurt",      "fork",     "knife", "spoon", "plate"}) {
        views.push_back(std::string("restaurant20/") + category + "/" + category + "_0.pcd");
    }
    return views;
}

}  // namespace oe3d::features
