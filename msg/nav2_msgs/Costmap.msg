std_msgs/Header header
nav2_msgs/CostmapMetaData metadata
uint8[] data
