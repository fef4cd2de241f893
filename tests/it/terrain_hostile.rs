//! Hostile GeoTIFFs, written byte by byte here (no GDAL needed): a minimal
//! little-endian file with one strip of Int16 heights and the three GeoTIFF
//! tags, read back exactly first so that every mutation below starts from
//! a file the reader takes. Then: every truncation, strip offsets and byte
//! counts past the end, a DEFLATE stream that inflates to 1 GiB behind a
//! 64 × 64 strip, huge declared sizes, and random byte mutations: each is
//! an error or a grid within the limits, never a panic, and no decode
//! inflates more than the header declares.

use flate2::Compression;
use flate2::write::ZlibEncoder;
use proptest::prelude::*;
use std::io::Write;
use stepstare::terrain::{DemLimits, GeoTiffError, decode};

/// TIFF field types.
const SHORT: u16 = 3;
const LONG: u16 = 4;
const DOUBLE: u16 = 12;

/// The parts of a one-strip Int16 GeoTIFF that the tests bend.
#[derive(Clone)]
pub(crate) struct Spec {
    width: u32,
    height: u32,
    /// 1 none, 8 DEFLATE.
    compression: u16,
    strip: Vec<u8>,
    /// Overrides of the strip's offset and byte count.
    offset: Option<u32>,
    byte_count: Option<u32>,
}

impl Spec {
    /// An uncompressed file of `width` × `height` heights, rows from the
    /// north, 0.001° apart, its north-west sample at 7.7005° E, 46.0995° N.
    pub(crate) fn plain(width: u32, height: u32, heights: &[i16]) -> Spec {
        let strip = heights.iter().flat_map(|h| h.to_le_bytes()).collect();
        Spec { width, height, compression: 1, strip, offset: None, byte_count: None }
    }

    /// The file: header, strip, IFD, then the IFD's arrays.
    pub(crate) fn bytes(&self) -> Vec<u8> {
        let mut out = b"II*\0".to_vec();
        let strip_at = 8u32;
        let ifd_at = (strip_at + self.strip.len() as u32 + 1) & !1;
        out.extend(ifd_at.to_le_bytes());
        out.extend(&self.strip);
        out.resize(ifd_at as usize, 0);
        let scale: Vec<u8> = [0.001f64, 0.001, 0.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        let tie: Vec<u8> = [0.0f64, 0.0, 0.0, 7.7, 46.1, 0.0].iter().flat_map(|v| v.to_le_bytes()).collect();
        // GeoKeys: version 1.1.0, 3 keys; geographic model, PixelIsArea, EPSG:4326.
        let keys: Vec<u8> = [1u16, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 1, 2048, 0, 1, 4326].iter().flat_map(|v| v.to_le_bytes()).collect();
        let entries = 13u32;
        let arrays_at = ifd_at + 2 + entries * 12 + 4;
        let (scale_at, tie_at, keys_at) = (arrays_at, arrays_at + 24, arrays_at + 72);
        let strip_len = self.strip.len() as u32;
        let fields: [(u16, u16, u32, u32); 13] = [
            (256, LONG, 1, self.width),
            (257, LONG, 1, self.height),
            (258, SHORT, 1, 16),
            (259, SHORT, 1, u32::from(self.compression)),
            (262, SHORT, 1, 1),
            (273, LONG, 1, self.offset.unwrap_or(strip_at)),
            (277, SHORT, 1, 1),
            (278, LONG, 1, self.height),
            (279, LONG, 1, self.byte_count.unwrap_or(strip_len)),
            (339, SHORT, 1, 2),
            (33550, DOUBLE, 3, scale_at),
            (33922, DOUBLE, 6, tie_at),
            (34735, SHORT, 16, keys_at),
        ];
        out.extend((entries as u16).to_le_bytes());
        for (tag, kind, count, value) in fields {
            out.extend(tag.to_le_bytes());
            out.extend(kind.to_le_bytes());
            out.extend(count.to_le_bytes());
            out.extend(value.to_le_bytes());
        }
        out.extend(0u32.to_le_bytes());
        out.extend(scale);
        out.extend(tie);
        out.extend(keys);
        out
    }
}

fn deflate(data: &[u8]) -> Vec<u8> {
    let mut z = ZlibEncoder::new(Vec::new(), Compression::default());
    z.write_all(data).unwrap();
    z.finish().unwrap()
}

fn heights(n: usize) -> Vec<i16> {
    (0..n).map(|i| (i as i16) * 7 - 300).collect()
}

#[test]
fn the_hand_made_file_reads_back_exactly() {
    let h = heights(12);
    for spec in [Spec::plain(4, 3, &h), Spec { compression: 8, strip: deflate(&Spec::plain(4, 3, &h).strip), ..Spec::plain(4, 3, &h) }] {
        let dem = decode(&spec.bytes(), DemLimits::default()).unwrap();
        assert_eq!((dem.width, dem.height), (4, 3));
        for row in 0..3 {
            for col in 0..4 {
                assert_eq!(dem.sample(col, row), Some(f64::from(h[row * 4 + col])), "({col}, {row})");
            }
        }
        let [west, south, east, north] = dem.bounds_deg();
        assert!((west - 7.7005).abs() < 1e-12 && (north - 46.0995).abs() < 1e-12, "{:?}", dem.bounds_deg());
        assert!((east - 7.7035).abs() < 1e-12 && (south - 46.0975).abs() < 1e-12);
    }
}

#[test]
fn every_truncation_is_an_error() {
    let full = Spec::plain(4, 3, &heights(12)).bytes();
    for len in 0..full.len() {
        assert!(decode(&full[..len], DemLimits::default()).is_err(), "{len} of {} bytes read as a grid", full.len());
    }
}

#[test]
fn offsets_and_byte_counts_past_the_end_are_errors() {
    let base = Spec::plain(4, 3, &heights(12));
    let len = base.bytes().len() as u32;
    for spec in [
        Spec { offset: Some(len + 10), ..base.clone() },
        Spec { offset: Some(u32::MAX - 4), ..base.clone() },
        Spec { byte_count: Some(u32::MAX), ..base.clone() },
        Spec { compression: 8, ..base.clone() },
        Spec { compression: 8, strip: deflate(&base.strip)[..6].to_vec(), ..base.clone() },
    ] {
        let e = decode(&spec.bytes(), DemLimits::default());
        assert!(e.is_err(), "offset {:?}, count {:?}, compression {}: read as a grid", spec.offset, spec.byte_count, spec.compression);
    }
}

#[test]
fn a_short_byte_count_on_an_uncompressed_strip_reads_the_declared_samples() {
    // The tiff crate reads an uncompressed strip's samples from its offset
    // whatever its byte count says: in the file, they are
    // the samples; past its end, an error.
    let h = heights(12);
    let short = Spec { byte_count: Some(3), ..Spec::plain(4, 3, &h) };
    let dem = decode(&short.bytes(), DemLimits::default()).unwrap();
    assert!((0..12).all(|i| dem.sample(i % 4, i / 4) == Some(f64::from(h[i]))));
    let mut cut = short.bytes();
    cut.truncate(8 + 10);
    assert!(decode(&cut, DemLimits::default()).is_err());
}

#[test]
fn a_deflate_bomb_behind_a_small_strip_inflates_only_the_strip() {
    // 1 GiB of zeros compresses to about 1 MB; the strip declares 64 × 64
    // samples (8 KiB): the reader inflates those and stops.
    let mut z = ZlibEncoder::new(Vec::new(), Compression::fast());
    let zeros = vec![0u8; 1 << 20];
    for _ in 0..1024 {
        z.write_all(&zeros).unwrap();
    }
    let bomb = z.finish().unwrap();
    assert!(bomb.len() < 8 << 20, "{} bytes", bomb.len());
    let spec = Spec { compression: 8, strip: bomb, ..Spec::plain(64, 64, &[0; 64 * 64]) };
    let dem = decode(&spec.bytes(), DemLimits::default()).unwrap();
    assert_eq!((dem.width, dem.height), (64, 64));
    assert!((0..64).all(|r| (0..64).all(|c| dem.sample(c, r) == Some(0.0))));
}

#[test]
fn huge_declared_sizes_are_refused_from_the_header() {
    for (w, h) in [(100_000, 100_000), (u32::MAX, 2), (2, u32::MAX), (20_000, 20_000)] {
        let spec = Spec { width: w, height: h, ..Spec::plain(4, 3, &heights(12)) };
        let limits = DemLimits { max_samples: 100_000_000, max_grid_bytes: 256 << 20 };
        match decode(&spec.bytes(), limits) {
            Err(GeoTiffError::TooLarge(_)) => {}
            other => panic!("{w} × {h}: {:?}", other.map(|d| (d.width, d.height))),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_files_are_errors_or_grids_within_the_limits(
        deflated in any::<bool>(),
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in prop::option::weighted(0.2, any::<prop::sample::Index>()),
    ) {
        let base = Spec::plain(16, 9, &heights(144));
        let spec = if deflated { Spec { compression: 8, strip: deflate(&base.strip), ..base } } else { base };
        let mut bytes = spec.bytes();
        for (at, value) in flips {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        if let Some(at) = cut {
            bytes.truncate(at.index(bytes.len()));
        }
        let limits = DemLimits { max_samples: 1 << 20, max_grid_bytes: 4 << 20 };
        if let Ok(dem) = decode(&bytes, limits) {
            prop_assert!((dem.width as u64) * (dem.height as u64) <= 1 << 20);
            prop_assert!(dem.bounds_deg().iter().all(|v| v.is_finite()));
        }
    }
}
