#
time timestamp              # when the state was updated
uint32 id                   # EndEffectorId
#
# The following state fields are tristate: 0 = false, 1 = true, 2 = unknown/unsupported
  uint8   STATE_FALSE = 0
  uint8   STATE_TRUE = 1
  uint8   STATE_UNKNOWN = 2
#
uint8   enabled             # enabled
uint8   calibrated          # calibration has completed
uint8   ready               # ready to grip
uint8   moving              # moving
uint8   gripping            # gripping
uint8   missed              # a grip/go/set reached the end of travel
uint8   error               # in an error state
uint8   reverse             # in reverse mode
#
float32 position            # percent of the maximum opening: 0 closed, 100 open
#
  float32 POSITION_CLOSED = 0.0
  float32 POSITION_OPEN   = 100.0
#
float32 force               # percent of the maximum force: 0 none, 100 max
#
  float32 FORCE_MIN = 0.0
  float32 FORCE_MAX = 100.0
#
string state                # JSON: other state information
#
string command              # from the last command message
string command_sender
uint32 command_sequence
