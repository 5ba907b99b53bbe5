//! Numbers as the page stores them: little-endian IEEE arrays, their bytes
//! grouped by place (every value's first byte, then every second byte, ...:
//! neighbouring samples share their high bytes, which then compress),
//! zlib-compressed and in base64. A 20 s run's columns shrink about three
//! times against the plain arrays; the page inflates them with the
//! browser's own `DecompressionStream`.
//! `f64` where the page must give back what the CSV says (times, the root
//! frame's position), `f32` where it only draws (plots, the other frames).

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use serde_json::{Value, json};

/// The bytes of `n` values of `width` bytes each, grouped by place.
fn grouped(bytes: &[u8], width: usize) -> Vec<u8> {
    let n = bytes.len() / width;
    let mut out = vec![0; bytes.len()];
    for (i, value) in bytes.chunks_exact(width).enumerate() {
        for (k, b) in value.iter().enumerate() {
            out[k * n + i] = *b;
        }
    }
    out
}

fn packed(bytes: &[u8], width: usize) -> String {
    STANDARD.encode(miniz_oxide::deflate::compress_to_vec_zlib(
        &grouped(bytes, width),
        9,
    ))
}

/// `{"f64": BASE64}`: the page makes a `Float64Array` of it.
pub fn f64s(values: impl IntoIterator<Item = f64>) -> Value {
    let bytes: Vec<u8> = values.into_iter().flat_map(f64::to_le_bytes).collect();
    json!({ "f64": packed(&bytes, 8) })
}

/// `{"f32": BASE64}`: the page makes a `Float32Array` of it.
pub fn f32s(values: impl IntoIterator<Item = f64>) -> Value {
    let bytes: Vec<u8> = values
        .into_iter()
        .flat_map(|v| (v as f32).to_le_bytes())
        .collect();
    json!({ "f32": packed(&bytes, 4) })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the page does, written again: base64, inflate, ungroup.
    fn unpacked(v: &Value, key: &str, width: usize) -> Vec<u8> {
        let z = STANDARD.decode(v[key].as_str().unwrap()).unwrap();
        let g = miniz_oxide::inflate::decompress_to_vec_zlib(&z).unwrap();
        let n = g.len() / width;
        (0..g.len())
            .map(|j| g[(j % width) * n + j / width])
            .collect()
    }

    #[test]
    fn arrays_round_trip_bit_for_bit() {
        let xs = [0.1, -2.5e-7, 1.0 / 3.0, 1234.5678, f64::MIN_POSITIVE];
        let back: Vec<f64> = unpacked(&f64s(xs), "f64", 8)
            .chunks(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(back, xs);
        let back32: Vec<f32> = unpacked(&f32s(xs), "f32", 4)
            .chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(back32, xs.map(|x| x as f32));
    }

    #[test]
    fn bytes_are_grouped_by_place() {
        assert_eq!(grouped(&[1, 2, 3, 4, 5, 6], 2), [1, 3, 5, 2, 4, 6]);
    }
}
