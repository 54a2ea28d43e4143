//! Networked channel of chapter 6: sampling, random bounded delay,
//! packet dropouts and zero-order hold at the receiver.

pub mod channel;

pub use channel::{Channel, ChannelConfig, ChannelStats, DelayModel, DropoutModel};
