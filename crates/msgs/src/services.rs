//! iceoryx2 service names, in one place. `master` is the operator's site,
//! `slave` the robot's; the link process carries `*_TX` topics to the
//! matching `*_RX` topics through the channel model.

/// Glove samples from the glove source (master).
pub const GLOVE: &str = "telehand/master/glove";
/// Intents leaving the master, before the link.
pub const INTENT_TX: &str = "telehand/master/intent";
/// Intents arriving at the slave, after the link.
pub const INTENT_RX: &str = "telehand/slave/intent";
/// Commands from the controller to the plant or hardware bridge.
pub const HAND_COMMAND: &str = "telehand/slave/hand_command";
/// Hand state leaving the slave, before the link back.
pub const HAND_STATE_TX: &str = "telehand/slave/hand_state";
/// Hand state arriving at the master, after the link back.
pub const HAND_STATE_RX: &str = "telehand/master/hand_state";
/// Measured hand and object state from an external plant (the MuJoCo
/// plant process, or a hardware driver) to the slave, with
/// `[slave] plant = "external"`; the plant reads [`HAND_COMMAND`].
pub const PLANT_STATE: &str = "telehand/plant/state";
/// Haptic feedback the master renders for the operator's glove (to the
/// recorder and the ROS 2 bridge; the master also sends it over UDP).
pub const FEEDBACK: &str = "telehand/master/feedback";
/// Heartbeats of every stage to the supervisor.
pub const HEARTBEAT: &str = "telehand/heartbeat";
/// Stage statistics to the supervisor and the recorder.
pub const STAGE_STATS: &str = "telehand/stats";

/// Every service, for cleanup and the recorder.
pub const ALL: [&str; 10] = [
    GLOVE,
    INTENT_TX,
    INTENT_RX,
    HAND_COMMAND,
    HAND_STATE_TX,
    HAND_STATE_RX,
    PLANT_STATE,
    FEEDBACK,
    HEARTBEAT,
    STAGE_STATS,
];
