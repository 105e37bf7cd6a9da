//! `meshshot diff`'s image readers: PNG and PNM (P6, P5, P3, P2) bytes in, RGB8 pixels or an
//! error out; a decoded image's buffer must match its size.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(img) = meshshot_core::io::image::decode_image(data, "fuzz") {
        assert_eq!(img.rgb.len(), img.width * img.height * 3);
    }
});
