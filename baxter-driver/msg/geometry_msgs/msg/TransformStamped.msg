# The pose of frame child_frame_id in frame header.frame_id.
std_msgs/Header header
string child_frame_id
Transform transform
