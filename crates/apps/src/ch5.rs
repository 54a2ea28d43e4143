//! Chapter 5: robust H∞ dynamic output-feedback yaw control by differential steering (J-turn, double lane change).
