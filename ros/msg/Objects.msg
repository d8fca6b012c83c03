# The objects of one sensor_msgs/PointCloud2, segmented and recognized. header is the cloud's
# (frame and stamp), so an answer can be matched to its cloud.
std_msgs/Header header
uint32 width               # the cloud's image size
uint32 height
# "" when the cloud was segmented; else why it could not be (a bad cloud, or no table plane),
# and objects is empty.
string status
float32[4] plane           # the table plane (nx, ny, nz, d), n . x + d = 0, n toward the camera
uint32 table_points
Object[] objects           # largest first
# Milliseconds spent on this cloud, by stage (wall time on the node's worker):
float64 queue_ms           # from the cloud's arrival at the node to the start of its processing
float64 decode_ms          # PointCloud2 to the library's cloud (checks included)
float64 segmentation_ms    # table plane and objects (scene::SegmentTableTop)
float64 recognition_ms     # every object's features and the memory's answer
float64 memory_ms          # re-reading the memory when another process changed it
int64 memory_generation    # the memory's committed changes when it answered
