//! ArUco `DICT_4X4_50` marker codes, exactly as OpenCV's predefined dictionary holds them.
//!
//! Each code is the marker's 4x4 inner bits in row-major order, most significant bit first
//! (bit 15 is the top-left cell), 1 = white, as `cv::aruco::Dictionary::getBitsFromByteList`
//! returns them for rotation 0. The values were read out of OpenCV 5.1's
//! `getPredefinedDictionary(DICT_4X4_50).bytesList` (its first two bytes per marker).
//! A rendered marker is 6x6 cells: a one-cell black border around the 4x4 bits.

/// The 50 marker codes of `DICT_4X4_50`, indexed by marker id.
pub const DICT_4X4_50: [u16; 50] = [
    0xb532, 0x0f9a, 0x332d, 0x9946, 0x549e, 0x79cd, 0x9e2e, 0xc4f2, 0xfeda, 0xcf56, 0xf991, 0x11a7, 0x0eb7,
    0x2a0f, 0x24b1, 0x263e, 0x4665, 0x6600, 0x6c5e, 0x76af, 0x868b, 0xb02b, 0xccd5, 0xdd82, 0xfe47, 0x9471,
    0xace4, 0xa554, 0x2123, 0x346f, 0x4415, 0x57b2, 0x9ecf, 0xf0cb, 0x08ae, 0x0929, 0x1875, 0x04ff, 0x0df6,
    0x1c5a, 0x1718, 0x2a28, 0x328c, 0x38b2, 0x24e8, 0x2eeb, 0x2d3f, 0x4b64, 0x502e, 0x5013,
];

/// Number of cells along a marker side including the black border.
pub const MARKER_CELLS: usize = 6;

/// Whether cell (`row`, `col`) of the 6x6 marker `id` is white. Row 0 is the top edge of the
/// marker as printed (OpenCV's first marker corner is its top-left). `None` for an unknown id.
pub fn cell_is_white(id: u32, row: usize, col: usize) -> Option<bool> {
    let code = *DICT_4X4_50.get(id as usize)?;
    if row == 0 || col == 0 || row >= MARKER_CELLS - 1 || col >= MARKER_CELLS - 1 {
        return Some(false);
    }
    let bit = (row - 1) * 4 + (col - 1);
    Some(code >> (15 - bit) & 1 == 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn border_is_black_and_unknown_id_is_none() {
        for i in 0..MARKER_CELLS {
            assert_eq!(cell_is_white(3, 0, i), Some(false));
            assert_eq!(cell_is_white(3, i, 5), Some(false));
        }
        assert_eq!(cell_is_white(50, 2, 2), None);
    }

    #[test]
    fn codes_keep_the_dictionarys_hamming_distance_under_rotation() {
        // DICT_4X4_50 has minimum Hamming distance 4 between any two markers in any rotation
        // and between a marker and its own rotations; a typo in a code would break that.
        fn rot(c: u16) -> u16 {
            let mut r = 0u16;
            for y in 0..4 {
                for x in 0..4 {
                    let b = c >> (15 - (y * 4 + x)) & 1;
                    // (y, x) -> (x, 3 - y)
                    let (ny, nx) = (x, 3 - y);
                    r |= b << (15 - (ny * 4 + nx));
                }
            }
            r
        }
        let mut min = u32::MAX;
        for (i, a) in DICT_4X4_50.iter().enumerate() {
            for (j, b) in DICT_4X4_50.iter().enumerate() {
                let mut c = *b;
                for k in 0..4 {
                    if i != j || k != 0 {
                        min = min.min((a ^ c).count_ones());
                    }
                    c = rot(c);
                }
            }
        }
        assert_eq!(min, 4);
    }
}
