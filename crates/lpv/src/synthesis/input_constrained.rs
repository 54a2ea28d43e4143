//! Gain-scheduled H∞ state feedback with an input constraint (chapter 7, Theorem 7.2, Lemma 7.3).
