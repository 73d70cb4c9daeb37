//! Path statistics (being written).
