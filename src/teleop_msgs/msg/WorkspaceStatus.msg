# Workspace enforcement for one haptic sample (listener.py, thesis 6.1.4).
# Positions are of the tool tip, in iiwa_link_0, metres; the stamp is the haptic sample's.
# Published for every sample on which a rule acted (or that changed `inside`), and otherwise
# at most every ~status_period of listener.py (20 ms): `samples` counts every sample.

uint8 RULE_Z=1          # rule 1: projected vertically onto a z limit
uint8 RULE_SPHERE=2     # rule 2: projected radially onto a sphere limit about joint 2
uint8 RULE_ANGLE=4      # rule 3: projected onto a plane of the opening angle
uint8 RULE_FORBIDDEN=8  # rule 4: behind the base or below z = 0, an error (no target sent)

Header header
geometry_msgs/Point raw           # scaled target before the constraint
geometry_msgs/Point constrained   # target after the constraint (what /Pose4kuka carries)
bool inside                       # the raw target was already inside the workspace
uint8 rules_applied               # bitmask of the RULE_* values that acted
string error                      # non-empty when rule 4 raised; the reason
uint32 samples                    # haptic samples accepted by listener.py so far, this one included
