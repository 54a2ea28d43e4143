//! SDPA sparse format reader and writer.
