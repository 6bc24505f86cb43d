# Parameters of the generated meshes (work-area frame W, metres: origin at the target hole's
# mouth = the workspace centre, z up along the hole axis, x along the centre line).
# `rosrun omni generate_meshes.py` rewrites meshes/*.stl from this file; a unit test checks the
# committed STL files match it.
prism:
  size: [0.12, 0.12, 0.04]   # foam prism box x, y, z; its top face is z = 0
  hole_diameter: 0.005       # target hole (thesis: 5 mm)
  hole_depth: 0.010          # blind hole depth
  segments: 32               # hole polygon (multiple of 8)
guide:
  height: 0.020              # bottom face above the prism top (thesis: 2 cm)
  hole_diameter: 0.005       # through-hole, same as the target (thesis)
  outer_radius: 0.06         # covers the reachable work area (0.075 m x 0.8)
  funnel_depth: 0.025        # rim height above the bottom face
  neck: 0.003                # length of the through-hole below the funnel
  segments: 64
# Burr model of the haptic meshes (meshes/*_haptic.stl; see omni.mesh_generator): the solids
# are grown horizontally by burr radius - clearance, so the proxy (the burr's axis tip) keeps
# the whole burr out of them. The burr diameter is kuka_params_rt.yaml's tool_thickness (5 mm,
# one source of truth); with the 5 mm holes the axis then has `clearance` of play in each hole.
burr:
  clearance: 0.0003          # radial play of the burr's axis in the target and guide holes
