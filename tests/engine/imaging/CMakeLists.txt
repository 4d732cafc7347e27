jenga_add_test(image_test image_test.cpp jenga_imaging)
jenga_add_test(jpeg_test jpeg_test.cpp jenga_imaging)
jenga_add_test(png_codec_test png_codec_test.cpp jenga_imaging)
