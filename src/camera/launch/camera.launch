<launch>
  <!-- Vision side (thesis 6.3): camera driver, RGB_reader.py, computation.py, PointCloud_reader.py. -->
  <arg name="driver" default="sim" doc="sim: simulated Acusense rendering config/sim_world.yaml from tf; real: start no driver here, run the camera's own ROS driver and set rgb_image/rgb_info"/>
  <arg name="camera_calibration" default="true" doc="true: camera mode (T_DIVOT^CUT measured by RGB_reader); false: CAD mode (65 mm along x); markerless: the block model registered to the depth images (no markers, no RGB_reader; computation.py serves /camera/calibrate)"/>
  <arg name="markers_config" default="$(find camera)/config/markers.yaml" doc="marker dictionary, ids, side lengths [mm]"/>
  <arg name="sim_world" default="$(find camera)/config/sim_world.yaml" doc="ground truth of the simulated scene [mm, deg]"/>
  <arg name="kuka_t_qr" default="$(find camera)/config/kukaTqr.csv" doc="T_KUKA^DIVOT, 4x4 mm (calibrate_fixed_point.py)"/>
  <arg name="cad_config" default="$(find camera)/config/cad.yaml" doc="CAD T_DIVOT^CUT, T_CUT^WS [mm], R_axis [deg]"/>
  <arg name="output_csv" default="$(find kuka)/config/KukaTWS.csv" doc="where computation.py writes T_KUKA^WS (4x4 mm)"/>
  <arg name="rgb_image" default="/camera/rgb/image_raw" doc="RGB image topic RGB_reader reads (rgb8, bgr8 or mono8)"/>
  <arg name="rgb_info" default="/camera/rgb/camera_info" doc="its CameraInfo (plumb_bob)"/>
  <arg name="rgb_rate" default="15.0" doc="sim RGB rate [Hz], 0.1..30 (Acusense: 15)"/>
  <arg name="depth_rate" default="10.0" doc="sim depth and cloud rate [Hz], 0.1..30 (Acusense: 10)"/>
  <arg name="noise_std" default="2.0" doc="sim pixel noise [grey levels], 0..50"/>
  <arg name="blur_sigma" default="0.5" doc="sim Gaussian blur [px], 0..10"/>
  <arg name="continuous" default="false" doc="RGB_reader: publish /camera/relative_pose every ~frames frames (else on /camera/calibrate)"/>
  <arg name="marker_idle_rate" default="2.0" doc="RGB_reader: frames a second detected between calibrations (every frame while one averages), 0..1000; 0: none"/>
  <arg name="calibrate_at_start" default="true" doc="computation.py calls /camera/calibrate at start (camera mode); false when something else (kuka_test.py at the calibration pose) calls it"/>
  <arg name="cloud_folder" default="" doc="PointCloud_reader .ply folder; empty: $ROS_HOME/clouds"/>
  <arg name="block_model" default="$(find camera)/config/block_model.yaml" doc="the work block's CAD solid [mm] (sim depth rendering, markerless registration)"/>
  <arg name="depth_noise_config" default="$(find camera)/config/depth_noise.yaml" doc="sim structured-light depth noise [mm, deg]; empty: an ideal depth sensor"/>
  <arg name="markerless_config" default="$(find camera)/config/markerless.yaml" doc="markerless registration: segmentation, ICP and the bounds a registration must meet [mm, deg]"/>
  <arg name="markerless_frames" default="3" doc="depth images fused per markerless calibration when /camera/calibrate asks for 0, 1..30"/>

  <node if="$(eval driver == 'sim')" pkg="camera" type="camera_node.py" name="camera_node" output="screen" required="true">
    <param name="driver" value="$(arg driver)"/>
    <param name="markers_config" value="$(arg markers_config)"/>
    <param name="sim_world" value="$(arg sim_world)"/>
    <param name="noise_std" value="$(arg noise_std)"/>
    <param name="rgb_rate" value="$(arg rgb_rate)"/>
    <param name="depth_rate" value="$(arg depth_rate)"/>
    <param name="blur_sigma" value="$(arg blur_sigma)"/>
    <param name="block_model" value="$(arg block_model)"/>
    <param name="cad_config" value="$(arg cad_config)"/>
    <param name="depth_noise_config" value="$(arg depth_noise_config)"/>
  </node>

  <!-- sim: the Acusense's perspective error (sim world's camera.detection) is applied to the
       measured relative pose between RGB_reader and computation (sim_camera_error.py) -->
  <node if="$(eval driver == 'sim' and camera_calibration != 'markerless')" pkg="camera" type="sim_camera_error.py" name="sim_camera_error" output="screen" required="true">
    <param name="markers_config" value="$(arg markers_config)"/>
    <param name="sim_world" value="$(arg sim_world)"/>
  </node>

  <node if="$(eval camera_calibration != 'markerless')" pkg="camera" type="RGB_reader.py" name="RGB_reader" output="screen" required="true">
    <remap if="$(eval driver == 'sim')" from="/camera/relative_pose" to="/camera/relative_pose_ideal"/>
    <remap from="image" to="$(arg rgb_image)"/>
    <remap from="camera_info" to="$(arg rgb_info)"/>
    <param name="markers_config" value="$(arg markers_config)"/>
    <param name="continuous" value="$(arg continuous)"/>
    <param name="idle_rate" value="$(arg marker_idle_rate)"/>
  </node>

  <node pkg="camera" type="computation.py" name="computation" output="screen" required="true">
    <param name="camera_calibration" value="$(arg camera_calibration)"/>
    <param name="kuka_t_qr" value="$(arg kuka_t_qr)"/>
    <param name="cad_config" value="$(arg cad_config)"/>
    <param name="output_csv" value="$(arg output_csv)"/>
    <param name="calibrate_at_start" value="$(arg calibrate_at_start)"/>
    <param name="block_model" value="$(arg block_model)"/>
    <param name="markerless_config" value="$(arg markerless_config)"/>
    <param name="markerless_frames" value="$(arg markerless_frames)"/>
  </node>

  <node pkg="camera" type="PointCloud_reader.py" name="PointCloud_reader" output="screen">
    <param name="folder" value="$(arg cloud_folder)"/>
  </node>
</launch>
