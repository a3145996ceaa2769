//! The names the simulator records, the data set reads, the node subscribes to and the
//! reports label: the topics of a drive (the node's inputs are remappable with `-r`, the
//! trainer's with the `*_topic` params) and the label codes of `/ground_truth/corner_cases`.

/// Accumulated lidar features, `grid_map_msgs/GridMap`.
pub const GRID: &str = "/lidar/grid";
/// One lidar revolution, `sensor_msgs/PointCloud2`.
pub const POINTS: &str = "/lidar/points";
/// The driven path, `nav_msgs/Odometry`: the demonstrations.
pub const ODOM: &str = "/odom";
pub const CLOCK: &str = "/clock";
/// Where the sensors sit on the vehicle, `tf2_msgs/TFMessage` (transient local, as
/// `robot_state_publisher` publishes it), and the transforms that move.
pub const TF_STATIC: &str = "/tf_static";
pub const TF: &str = "/tf";
/// The world's true traversability per grid (simulator only, `nav_msgs/OccupancyGrid`).
pub const TRUTH: &str = "/ground_truth/cost";
/// Each cell's [`CornerCase`] code per grid (simulator only, `nav_msgs/OccupancyGrid`).
pub const CORNER_CASES: &str = "/ground_truth/corner_cases";
pub const DIAGNOSTICS: &str = "/diagnostics";

/// Corner-case classes, for evaluation: what a cell is an instance of (its code is the
/// value of its cell on [`CORNER_CASES`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i8)]
pub enum CornerCase {
    None = 0,
    Stairs = 1,
    Grass = 2,
    BollardCore = 3,
    /// Cells the truth calls free within 0.7 m of a bollard (the prior's 0.6 m inflation plus
    /// a cell): the room a careful driver has that the prior takes away.
    BollardSurroundings = 4,
    /// The drivable surface of a grated ramp.
    Slope = 5,
    /// The drivable floor under a deck.
    UnderpassFloor = 6,
}

impl CornerCase {
    pub const ALL: [CornerCase; 6] = [
        CornerCase::Stairs,
        CornerCase::Grass,
        CornerCase::BollardCore,
        CornerCase::BollardSurroundings,
        CornerCase::Slope,
        CornerCase::UnderpassFloor,
    ];

    pub fn from_code(code: i8) -> CornerCase {
        CornerCase::ALL.into_iter().find(|c| *c as i8 == code).unwrap_or(CornerCase::None)
    }

    pub fn name(self) -> &'static str {
        match self {
            CornerCase::None => "none",
            CornerCase::Stairs => "stairs",
            CornerCase::Grass => "grass",
            CornerCase::BollardCore => "bollard core",
            CornerCase::BollardSurroundings => "bollard surroundings",
            CornerCase::Slope => "slope",
            CornerCase::UnderpassFloor => "underpass floor",
        }
    }

    /// Whether the truth calls these cells lethal (the cost a good model gives them is high).
    pub fn lethal(self) -> bool {
        matches!(self, CornerCase::Stairs | CornerCase::Grass | CornerCase::BollardCore)
    }
}
