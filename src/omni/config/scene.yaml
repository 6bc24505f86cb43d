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
