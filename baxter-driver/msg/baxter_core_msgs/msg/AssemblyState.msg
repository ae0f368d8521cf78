bool ready               # true if enabled and ready to operate, e.g. not homing
bool enabled             # true if enabled
bool stopped             # true if stopped: e-stop asserted
bool error               # true if a component of the assembly has an error
#
# Specific to the robot's top-level assembly:
uint8  estop_button      # one of:
  uint8   ESTOP_BUTTON_UNPRESSED = 0   # not stopped, button not pressed
  uint8   ESTOP_BUTTON_PRESSED   = 1
  uint8   ESTOP_BUTTON_UNKNOWN   = 2   # the stop was asserted by a non-user source
  uint8   ESTOP_BUTTON_RELEASED  = 3   # was pressed, now released, robot still stopped
#
uint8  estop_source      # when stopped, the source of the stop; one of:
  uint8  ESTOP_SOURCE_NONE      = 0   # not stopped
  uint8  ESTOP_SOURCE_USER      = 1   # the red button
  uint8  ESTOP_SOURCE_UNKNOWN   = 2
  uint8  ESTOP_SOURCE_FAULT     = 3   # a joint fault
  uint8  ESTOP_SOURCE_BRAIN     = 4   # a lapse of the brain heartbeat
