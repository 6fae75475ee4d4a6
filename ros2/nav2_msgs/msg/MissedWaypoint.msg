# A waypoint FollowWaypoints did not reach: its index in the goal, the pose, and why (the task's error code)
uint32 index
geometry_msgs/PoseStamped goal
uint16 error_code
