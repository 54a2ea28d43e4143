//! lpvev-lmi
