//! Chapter 2: sliding-mode H∞ sideslip observer with uncertain scheduling measurements, Observer 1 vs Observer 2 on two tests (Tables 2.1, 2.2).
