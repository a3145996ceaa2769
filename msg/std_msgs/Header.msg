# Standard metadata for higher-level stamped data types.
builtin_interfaces/Time stamp
string frame_id
