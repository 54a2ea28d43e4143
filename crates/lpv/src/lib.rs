//! lpvev-lpv
