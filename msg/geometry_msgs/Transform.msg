# This represents the transform between two coordinate frames in free space.

geometry_msgs/Vector3 translation
geometry_msgs/Quaternion rotation
