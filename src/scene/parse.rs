//! TOML scene parsing (being written).
