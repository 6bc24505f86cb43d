# Markerless registration of the work block (camera.registration; computation.py in
# camera_calibration:=markerless). Millimetres and degrees.
#
# voxel_mm: the fused cloud is averaged over voxels of this size before registration.
# table_band_mm: RANSAC inlier band of the table plane; points within it are the table.
# top_band_mm: points this close to the block's top height above the table are its top face.
# min_top_points: fewer top-face points than this: no block in the cloud (refused).
# coarse_cell_mm / coarse_yaw_step_deg: the global 2D search of the top face (template over
#   position and yaw on the table plane), refined at half the cell and a tenth of the step.
# icp_max_distance_mm: correspondence distance per ICP stage (coarse to fine), point-to-plane
#   from the cloud to the model plus point-to-point both ways (docs/camera.md says why).
# icp_iterations: per stage at most; a stage stops early when the update is below 1 um / 1e-4 deg.
# max_rms_mm: refused when the point-to-plane RMS residual of the inliers is larger.
# min_fitness: refused when fewer of the block's cloud points than this fraction have a model
#   point within the last stage's distance.
# min_overlap: refused when fewer of the model's top-face samples than this fraction
#   have a cloud point within that distance (the block mostly occluded or not all in view).
# min_outline: refused when fewer of the model's outline samples (the top face's edges and the
#   hole's mouth) than this fraction have a rim point of the cloud within that distance, facing
#   the same way: edges out of view or occluded, or a match onto the wrong edges.
# max_tilt_deg: refused when the registered top face is tilted more than this from the table.
voxel_mm: 0.8
table_band_mm: 2.0
top_band_mm: 3.0
min_top_points: 1500
coarse_cell_mm: 2.0
coarse_yaw_step_deg: 2.0
icp_max_distance_mm: [4.0, 2.0, 1.0]
icp_iterations: 15
max_rms_mm: 0.5
min_fitness: 0.6
min_overlap: 0.85
min_outline: 0.7
max_tilt_deg: 3.0
