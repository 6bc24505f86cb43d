# CAD model of the work block (the foam prism wedged in its holder, thesis 5.2 and Figure 6.12)
# for markerless registration, in the block's frame qr_cut (origin and axes of the work-block
# marker's place on the top face, z up out of it), millimetres. Read by camera.block_solid
# (camera_node.py renders the simulated solids with it, computation.py registers it).
#
# top_mm: the top face [x_min, x_max, y_min, y_max] in qr_cut (as sim_world.yaml's work_block).
# height_mm: from the top face down to the table (the holder stands on the table).
# hole_diameter_mm / hole_depth_mm: the target hole (omni's scene.yaml prism: 5 mm, 10 mm); its
#   centre is cad.yaml's cut_to_ws_mm (T_CUT^WS, one source), so the registered block frame
#   gives the workspace centre by the same T_CUT^WS as the marker chain.
# hole_segments: facets of the hole's wall (rendering and model sampling).
# sample_spacing_mm: grid step of the model's surface samples for ICP.
top_mm: [-27.0, 95.0, -32.0, 32.0]
height_mm: 88.8575
hole_diameter_mm: 5.0
hole_depth_mm: 10.0
hole_segments: 16
sample_spacing_mm: 1.0
