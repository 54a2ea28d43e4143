//! Chapter 4: steering-actuator fault detection with the mixed finite-frequency H−/H∞ detector (Table 4.1, stuck and 95 % faults).
