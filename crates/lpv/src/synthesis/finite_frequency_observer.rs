//! Finite-frequency H∞ observer by the generalised KYP lemma (chapter 3, Theorem 3.2, Corollary 3.1).
