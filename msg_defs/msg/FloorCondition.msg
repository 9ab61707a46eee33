# The floor condition a node's slip models use: the available coefficient of friction of the
# sole on the floor (seed 000 Sec. 4, Table 1). Topic /floor/condition, reliable + transient local
# (latched: a late subscriber or a recorder gets the newest one); published at start-up and at
# every change of the floor parameters. header.stamp = the time the condition took effect.
std_msgs/Header header
string name                    # "dry", "soap" (core/friction/floors.py FLOORS) or "custom"
float64 mu_static              # available COF while the sole sticks
float64 mu_kinetic             # ... while it slides
string source                  # who says so: the node and how it was set ("params", "parameter set", "scene")
