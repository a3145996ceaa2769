std_msgs/Header header
grid_map_msgs/GridMapInfo info
string[] layers
string[] basic_layers
# One column-major matrix per layer; index (0,0) is the +x/+y corner.
std_msgs/Float32MultiArray[] data
# Circular-buffer start index along x (row) and y (column).
uint16 outer_start_index
uint16 inner_start_index
