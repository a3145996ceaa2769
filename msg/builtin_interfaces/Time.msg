# Time indicates a specific point in time, relative to a clock's 0 point.
int32 sec
uint32 nanosec
