//! The `knotwork` command line.
