//! Robust H∞ dynamic output feedback by the linearising change of variables (chapter 5, Theorems 5.1, 5.2).
