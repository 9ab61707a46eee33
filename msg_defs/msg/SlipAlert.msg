# Slip alert for assistive devices. Published on the alert QoS: reliable, transient local, keep-last
# 1000 (shoe_floor_ros.ros.qos.ALERT_DEPTH), so a late-joining or briefly busy subscriber loses none.
# header.stamp = publish time; trigger_stamp = stamp of the sample that triggered it (host clock):
# the first sample of the evidence; decision_stamp = the sample that completed the debounce, i.e.
# the one whose arrival made the alert (header.stamp - decision_stamp = processing latency).
uint8 TYPE_PARTIAL_SLIP = 1    # slip fraction rising past a threshold while the patch still holds
uint8 TYPE_ONSET = 2           # global slip begins
uint8 TYPE_TERMINATION = 3     # stick region re-formed

uint8 SOURCE_MODEL = 1         # beam-spring friction model
uint8 SOURCE_RCOF = 2          # RCOF above available COF
uint8 SOURCE_VISION = 4        # dot slip field
uint8 SOURCE_FUSED = 8         # fused wrench detector (RCOF vs online COF + Coulomb signature)
# source is the evidence that decided; evidence_mask is every source that agreed (bitwise OR)

std_msgs/Header header
builtin_interfaces/Time trigger_stamp
builtin_interfaces/Time decision_stamp
uint8 type
string foot                    # "left" or "right"
uint8 source
uint8 evidence_mask
float64 rcof                   # NaN never: 0 with rcof_valid false when the gate is closed
bool rcof_valid
float64 available_cof
float64 slip_fraction
float64 confidence             # 0..1
uint32 sequence
