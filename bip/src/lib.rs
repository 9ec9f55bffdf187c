//! bip
