# One detected ArUco marker (RGB_reader.py, thesis 6.3 and Appendix D.2).
int32 id
float64 side_length            # printed side length [m]
geometry_msgs/Pose pose        # marker frame in the camera frame of the image header
float64 reprojection_error     # RMS corner reprojection error [px]
