# A 2-D grid map, row-major, cell (0,0) at info.origin; 0..100 occupancy, -1 unknown.
std_msgs/Header header
nav_msgs/MapMetaData info
int8[] data
