//! OBJ loading (being written).
pub fn load_obj() {}
