//! Mixed finite-frequency H−/H∞ fault detector with two-disk pole placement (chapter 4, Theorems 4.2, 4.4, 4.6, Corollary 4.1).
