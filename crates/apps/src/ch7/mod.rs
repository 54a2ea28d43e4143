//! Chapter 7: LPV lateral control of a four-wheel-independently-actuated EV with input constraints, control allocation, tyre-force observer and motor control.

pub mod model;
