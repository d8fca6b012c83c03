# oe3d_crop_benchmark: Washington RGB-D crop views to points (wrgbd_crop.h); it writes its own
# 150 x 150 crop (from a real Kinect scene) with libpng, hence PNG::PNG.
find_package(PNG REQUIRED)
oe3d_add_benchmarks(io LIBS PNG::PNG)
