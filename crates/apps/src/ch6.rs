//! Chapter 6: robust H∞ path following with network delay and packet dropout (Controllers 1 and 2).
