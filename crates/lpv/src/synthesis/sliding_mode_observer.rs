//! Sliding-mode H∞ observer with uncertain scheduling measurements (chapter 2, Theorems 2.1–2.4, Corollary 2.1).
