//! Robust H∞ state feedback under network delay and packet dropout (chapter 6, Theorem 6.1, Corollary 6.1).
