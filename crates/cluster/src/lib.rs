//! magfix-cluster
