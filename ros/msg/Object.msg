# One segmented object of a cloud and the memory's answer for it, as `oe3d scene recognize`
# gives them. Objects are numbered largest first (index), as every `oe3d scene` command numbers
# them with the same parameters.
uint32 index
string category            # the answer; "unknown" when rejected or when nothing is known
bool unknown               # category == "unknown"
bool answered              # false when the object had too few points for features (no ranking)
float64 distance           # object-category distance of the answer (of the nearest when unknown)
float64 normalised_distance  # distance over the nearest category's spread (the unknown rule's)
string nearest             # the nearest category ("" when not answered)
uint32 points              # points of the object
geometry_msgs/Point centroid  # in the cloud's frame, metres
geometry_msgs/Point min       # axis-aligned bounding box in the cloud's frame
geometry_msgs/Point max
float32 height             # highest point above the table, metres
# The image box (inclusive pixel rectangle) of the object in the organized cloud.
uint32 col_min
uint32 row_min
uint32 col_max
uint32 row_max
# The object's points as indices into the cloud (row * width + col), ascending: its pixel mask.
uint32[] indices
