//! File output and input: atomic writes, JSON/TOML/markdown, and `.npy` arrays.
//!
//! Everything the suite writes goes through [`write_atomic`], so a reader (or a resumed
//! run) never sees a half-written file: either the old content, the new content, or no file.

mod atomic;
mod npy;
mod text;

pub use atomic::{write_atomic, write_atomic_to_file};
pub use npy::{
    NPY_F64_DESCR, NPY_U8_DESCR, npy_f64_bytes, npy_u8_bytes, parse_npy_f64, parse_npy_u8,
    read_npy_f64, read_npy_u8, write_npy_f64, write_npy_u8,
};
pub use text::{
    read_json, read_text, read_toml, to_json_string, write_json, write_markdown, write_toml,
};
