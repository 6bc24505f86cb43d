# All markers detected in one image; header.frame_id is the camera's optical frame.
Header header
MarkerPose[] markers
