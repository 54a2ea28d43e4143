//! Chapter 3: model identification and the finite-frequency H∞ sideslip observer (Table 3.2, Figs 3.11–3.14).
