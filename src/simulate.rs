//! Synthetic surveys with known truth (see `magfix simulate`).
