//! The chapter-7 design model, defined once in
//! [`lpvev_lpv::model::yaw_moment`] (Table 7.1 and the assumptions
//! A7-01…A7-05 as [`DesignData::default`]); re-exported here for the
//! chapter's code.

pub use lpvev_lpv::model::yaw_moment::{inverse_midpoint, DesignData, G};

#[cfg(test)]
mod tests {
    #[test]
    fn gravity_is_the_simulator_s() {
        assert_eq!(super::G, lpvev_vehicle::params::G);
    }
}
