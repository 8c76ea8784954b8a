//! Every located error message of the scene parser (`crates/luz-pov/src`), each triggered by a
//! tiny scene, with the exact place it is reported at. These complement `bad_input.rs`'s
//! `CASES` (which already cover 29 of the messages): each case here is a message, or a source
//! site of a message, that those do not reach.
//!
//! [`MORE_CASES`] has `CASES`'s shape: (name, scene text, expected message part, line, column),
//! the scene written as `NAME.pov` in a scratch folder and rendered with
//! `luz render NAME.pov --output NAME.png --width 16 --height 12 --quiet` and
//! `LUZ_MAX_LOOP_ITERATIONS=200000`: exit code 1, no output file, `NAME.pov:LINE:COL: error`
//! and the message part in stderr. A few scenes read themselves, so they rely on being named
//! `NAME.pov` (said in their group's comment).
//!
//! [`MORE_CASES_WITH_FILES`] also writes the listed files next to the scene first; its location
//! is `FILE:LINE:COL: error`, FILE being the file named in the case (an include file or the scene).

/// (name, scene text, expected message part, line, column of the error).
pub const MORE_CASES: &[(&str, &str, &str, usize, usize)] = &[
    // expr.rs `parse_float`: a vector, or another kind, where a float is wanted;
    // objects.rs `parse_float_no_gt`: the same message inside `matrix < >`.
    (
        "float_got_vector",
        "sphere { 0, <1, 2, 3> }\n",
        "expected a float, found a vector",
        1,
        13,
    ),
    (
        "float_got_string",
        "sphere { 0, \"r\" }\n",
        "expected a float, found a string",
        1,
        13,
    ),
    (
        "matrix_string",
        "sphere { 0, 1 matrix <1, \"a\", 3> }\n",
        "expected a float, found a string",
        1,
        26,
    ),
    // objects.rs `parse_poly`: the coefficient count, the order, a polynomial's powers.
    (
        "poly_coefficient_count",
        "poly { 2, <1, 0, 0, 0, 1, 0, 0, 1, 0> }\n",
        "a poly of order 2 has 10 coefficients, found 9",
        1,
        11,
    ),
    (
        "cubic_coefficient_count",
        "cubic { <1, 2, 3> }\n",
        "a cubic of order 3 has 20 coefficients, found 3",
        1,
        9,
    ),
    (
        "poly_order",
        "poly { 40, <1, 2, 3> }\n",
        "a poly's order is a whole number from 2 to 35, found 40",
        1,
        8,
    ),
    (
        "polynomial_power",
        "polynomial { 2, xyz(3, 0, 0): 1 }\n",
        "a power of a polynomial of order 2 is a whole number from 0 to 2, found 3",
        1,
        21,
    ),
    (
        "polynomial_degree",
        "polynomial { 2, xyz(2, 1, 0): 1 }\n",
        "a term of degree above the polynomial's order 2",
        1,
        17,
    ),
    // objects.rs: a superellipsoid's exponents.
    (
        "superellipsoid_exponent",
        "superellipsoid { <0, 1> }\n",
        "a superellipsoid's exponents must be positive, found <0, 1>",
        1,
        18,
    ),
    // text.rs `parse_text`: a missing font, a file that is not a font, no `ttf`.
    (
        "text_missing_font",
        "text { ttf \"no-such-font.ttf\" \"a\" 1, 0 }\n",
        "cannot find font file \"no-such-font.ttf\"",
        1,
        12,
    ),
    (
        "text_not_a_font",
        "text { ttf \"text_not_a_font.pov\" \"a\" 1, 0 }\n",
        "\"text_not_a_font.pov\" is not a TrueType font",
        1,
        12,
    ),
    (
        "text_without_ttf",
        "text { \"a.ttf\" \"a\" 1, 0 }\n",
        "a text object starts with `ttf \"FONT.ttf\"`",
        1,
        8,
    ),
    // objects.rs `parse_prism`: too few points, an outline cut short.
    (
        "prism_points",
        "prism { 0, 1, 2, <0, 0>, <1, 0> }\n",
        "a prism with a linear_spline needs a whole number of at least 3 points, found 2",
        1,
        15,
    ),
    (
        "prism_bezier_short",
        "prism { bezier_spline 0, 1, 6, <0, 0>, <1, 0>, <1, 1>, <0, 0>, <2, 2>, <3, 3> }\n",
        "too few points in the prism's bezier_spline",
        1,
        29,
    ),
    // objects.rs `parse_lathe`: too few points, Bézier points not in fours.
    (
        "lathe_points",
        "lathe { cubic_spline 3, <0, 0>, <1, 0>, <1, 1> }\n",
        "a lathe with a cubic_spline needs a whole number of at least 4 points, found 3",
        1,
        22,
    ),
    (
        "lathe_bezier_fours",
        "lathe { bezier_spline 5, <0, 0>, <1, 0>, <1, 1>, <0, 1>, <0, 2> }\n",
        "a lathe's bezier_spline takes points in fours, found 5",
        1,
        23,
    ),
    // objects.rs `parse_sor`: too few points, a negative radius, heights not
    // increasing, an end level with the point two along.
    (
        "sor_points",
        "sor { 3, <0, 0>, <1, 1>, <0, 2> }\n",
        "a sor needs a whole number of at least 4 points, found 3",
        1,
        7,
    ),
    (
        "sor_negative_radius",
        "sor { 4,\n  <0, 0>, <-1, 1>, <1, 2>, <0, 3> }\n",
        "a sor's radii must not be negative, found <-1, 1>",
        2,
        11,
    ),
    (
        "sor_heights",
        "sor { 5, <0, 0>, <1, 1>, <1, 2>, <1, 1.5>, <0, 3> }\n",
        "a sor's heights must increase from its second point to its second last, found 1.5 after 2",
        1,
        34,
    ),
    (
        "sor_level_end",
        "sor { 4, <0, 0>, <1, 1>, <1, 2>, <0, 1> }\n",
        "a sor's last point is level with the point two along, which leaves its end no slope",
        1,
        34,
    ),
    // objects.rs `parse_ovus`: negative radii; POV-Ray 3.8's distance and radius.
    (
        "ovus_radii",
        "ovus { -1, 0.5 }\n",
        "an ovus's radii must not be negative, found -1, 0.5",
        1,
        8,
    ),
    (
        "ovus_distance",
        "ovus { 1, 0.5 distance 0.5 }\n",
        "an ovus's distance (0.5) must be at least its bottom radius (1)",
        1,
        15,
    ),
    (
        "ovus_joining_radius",
        "ovus { 1, 0.5 radius 1 }\n",
        "an ovus's joining radius (1) must be at least half the sum of its radii and distance (1.25)",
        1,
        15,
    ),
    // objects.rs `parse_lemon`: a negative radius, apex and base together.
    (
        "lemon_radius",
        "lemon { <0, 1, 0>, 0.5, <0, 0, 0>, -0.2, 1 }\n",
        "a lemon's radii must not be negative, found -0.2",
        1,
        36,
    ),
    (
        "lemon_degenerate",
        "lemon { <0, 1, 0>, 0.5, <0, 1, 0>, 0.2, 1 }\n",
        "a lemon's apex and base must be apart",
        1,
        9,
    ),
    // objects.rs `parse_bicubic_patch`: no type, a bad type, too few and too many points;
    // `parse_sphere_sweep`: no spline, too few spheres for the spline.
    (
        "bicubic_no_type",
        "bicubic_patch { <0,0,0>, <1,0,0>, <2,0,0>, <3,0,0>, <0,1,0>, <1,1,0>, <2,1,0>, <3,1,0>, <0,2,0>, <1,2,0>, <2,2,0>, <3,2,0>, <0,3,0>, <1,3,0>, <2,3,0>, <3,3,0> }\n",
        "a bicubic_patch needs its `type` (0 or 1) before its points",
        1,
        1,
    ),
    (
        "bicubic_bad_type",
        "bicubic_patch { type -1 <0,0,0>, <1,0,0>, <2,0,0>, <3,0,0>, <0,1,0>, <1,1,0>, <2,1,0>, <3,1,0>, <0,2,0>, <1,2,0>, <2,2,0>, <3,2,0>, <0,3,0>, <1,3,0>, <2,3,0>, <3,3,0> }\n",
        "a bicubic_patch's type is 0 or 1, found -1",
        1,
        22,
    ),
    (
        "bicubic_too_few",
        "bicubic_patch { type 1 <0,0,0>, <1,0,0>, <2,0,0>, <3,0,0>, <0,1,0>, <1,1,0>, <2,1,0>, <3,1,0>, <0,2,0>, <1,2,0>, <2,2,0>, <3,2,0>, <0,3,0>, <1,3,0>, <2,3,0> }\n",
        "a bicubic_patch takes 16 control points, found 15",
        1,
        158,
    ),
    (
        "bicubic_too_many",
        "bicubic_patch { type 1 <0,0,0>, <1,0,0>, <2,0,0>, <3,0,0>, <0,1,0>, <1,1,0>, <2,1,0>, <3,1,0>, <0,2,0>, <1,2,0>, <2,2,0>, <3,2,0>, <0,3,0>, <1,3,0>, <2,3,0>, <3,3,0>, <4,4,0> }\n",
        "a bicubic_patch takes 16 control points, found more",
        1,
        168,
    ),
    (
        "sweep_no_spline",
        "sphere_sweep { 2, <0,0,0>, 1, <1,0,0>, 1 }\n",
        "a sphere_sweep starts with its spline: linear_spline, cubic_spline or b_spline, found the number 2",
        1,
        16,
    ),
    (
        "sweep_too_few",
        "sphere_sweep { b_spline 3, <0,0,0>, 1, <1,0,0>, 1, <2,0,0>, 1 }\n",
        "a sphere_sweep with a b_spline needs a whole number of at least 4 spheres, found 3",
        1,
        25,
    ),
    // parser/fileio.rs: `#fopen` outside the folders a scene may read or write,
    // a bad mode, `#read` of a file not opened, and bad data in a read file.
    (
        "fopen_read_outside",
        "#fopen F \"/etc/hostname\" read\n",
        "refusing to read /etc/hostname",
        1,
        10,
    ),
    (
        "fopen_write_outside",
        "#fopen F \"/tmp/luz-fopen-outside.txt\" write\n",
        "refusing to write /tmp/luz-fopen-outside.txt: a scene may write only under its own folder",
        1,
        10,
    ),
    (
        "fopen_mode",
        "#fopen F \"f.txt\" readwrite\n",
        "expected `read`, `write` or `append` after #fopen's file name",
        1,
        18,
    ),
    (
        "read_not_open",
        "#read (G, A)\n",
        "`G` is not a file opened by #fopen",
        1,
        8,
    ),
    // scene.rs `parse_camera`: a cylinder camera's type.
    (
        "cylinder_camera_type",
        "camera { cylinder 5 location -5*z }\n",
        "a cylinder camera is of type 1, 2, 3 or 4, found 5",
        1,
        19,
    ),
    // expr.rs `parse_string`: not a string.
    (
        "string_got_float",
        "#include 5\n",
        "expected a string, found a float",
        1,
        10,
    ),
    // expr.rs `parse_color`: a word that cannot start a colour.
    (
        "colour_got_keyword",
        "sphere { 0, 1 pigment { color sphere } }\n",
        "expected a colour, found `sphere`",
        1,
        31,
    ),
    // expr.rs `value_truth` (from `parse_unary`'s `!`; its `? :` caller only ever passes a number).
    (
        "not_of_string",
        "#declare X = !\"a\";\n",
        "expected a float condition, found a string",
        1,
        14,
    ),
    // expr.rs `apply_binary`: a number and a string combined; vectors compared.
    (
        "float_plus_string",
        "#declare S = 1 + \"b\";\n",
        "operator `+` cannot combine a float and a string",
        1,
        16,
    ),
    (
        "compare_vectors",
        "#declare B = (<1, 2, 3> = <1, 2, 3>);\n",
        "`=` compares floats, not vectors",
        1,
        25,
    ),
    // expr.rs `parse_unary`: `-` before a string.
    (
        "negate_string",
        "#declare S = -\"a\";\n",
        "cannot negate a string",
        1,
        14,
    ),
    // expr.rs `parse_members`: no member name, an unknown member, a member past the vector's size.
    (
        "member_name_missing",
        "#declare V = <1, 2, 3>;\n#declare X = V.<1>;\n",
        "expected a member name after `.`",
        2,
        16,
    ),
    (
        "unknown_member",
        "#declare V = <1, 2, 3>;\n#declare X = V.w;\n",
        "unknown member `.w`",
        2,
        16,
    ),
    (
        "member_beyond_vector",
        "#declare V = <1, 2>;\n#declare X = V.z;\n",
        "`.z` is beyond the vector's 2 components",
        2,
        16,
    ),
    // expr.rs `parse_primary`: a vector as a vector component; a token that starts no expression.
    (
        "vector_component_vector",
        "#declare V = <1, <2, 3>, 4>;\n",
        "a vector component must be a float, found a vector",
        1,
        18,
    ),
    (
        "expected_expression",
        "#declare A = );\n",
        "expected an expression, found `)`",
        1,
        14,
    ),
    // expr.rs `parse_identifier_primary`: an array element never set.
    (
        "array_element_unset",
        "#declare A = array[3];\n#declare B = A[1];\n",
        "element A[1.0] was never initialised",
        2,
        14,
    ),
    // expr.rs `float_args` and `vec_args`: argument counts and types of built-in functions.
    (
        "float_fn_arg_count",
        "#declare X = sin(1, 2);\n",
        "sin takes 1 argument(s), got 2",
        1,
        14,
    ),
    (
        "float_fn_arg_type",
        "#declare X = sin(\"a\");\n",
        "sin takes floats, got a string",
        1,
        14,
    ),
    (
        "vector_fn_arg_count",
        "#declare X = vlength(<1, 2, 3>, 1);\n",
        "vlength takes 1 argument(s), got 2",
        1,
        14,
    ),
    (
        "vector_fn_arg_type",
        "#declare X = vlength(\"a\");\n",
        "vlength takes numbers, got a string",
        1,
        14,
    ),
    // expr.rs `parse_builtin` (the built-in functions, one case a message).
    (
        "sqrt_negative",
        "#declare X = sqrt(-1);\n",
        "sqrt(-1) is not a finite number",
        1,
        14,
    ),
    (
        "mod_zero",
        "#declare X = mod(5, 0);\n",
        "mod(5, 0): division by zero",
        1,
        14,
    ),
    (
        "pow_overflow",
        "#declare X = pow(10, 400);\n",
        "pow(10, 400) is not a finite number",
        1,
        14,
    ),
    (
        "min_of_string",
        "#declare X = min(1, \"a\");\n",
        "min takes floats",
        1,
        14,
    ),
    (
        "select_two_args",
        "#declare X = select(1, 2);\n",
        "select takes 3 or 4 arguments",
        1,
        14,
    ),
    (
        "select_string_condition",
        "#declare X = select(\"a\", 1, 2);\n",
        "select's first argument is a float",
        1,
        14,
    ),
    (
        "vnormalize_zero",
        "#declare V = vnormalize(<0, 0, 0>);\n",
        "vnormalize of a zero-length vector",
        1,
        14,
    ),
    // scene.rs `parse_mesh_camera`: no mesh, a distribution type out of range, and
    // `smooth` with a distribution other than 3.
    (
        "mesh_camera_without_mesh",
        "camera {\n  mesh_camera { 1 0 }\n}\nsphere { 0, 1 }\n",
        "mesh_camera: expected a mesh or mesh2",
        2,
        21,
    ),
    (
        "mesh_camera_distribution_out_of_range",
        "camera { mesh_camera { 1, 7, mesh { triangle { 0, x, y } } } }\nsphere { 0, 1 }\n",
        "the distribution type is 0, 1, 2 or 3, found 7",
        1,
        27,
    ),
    (
        "mesh_camera_smooth_not_uv",
        "camera { mesh_camera { 1 0\n  mesh { triangle { 0, x, y } } smooth } }\nsphere { 0, 1 }\n",
        "smooth can only be used with distribution type 3",
        2,
        33,
    ),
    (
        "vaxis_rotate_two_args",
        "#declare V = vaxis_rotate(<1, 0, 0>, <0, 1, 0>);\n",
        "vaxis_rotate takes a vector, an axis and an angle",
        1,
        14,
    ),
    (
        "vaxis_rotate_zero_axis",
        "#declare V = vaxis_rotate(<1, 0, 0>, <0, 0, 0>, 90);\n",
        "vaxis_rotate about a zero-length axis",
        1,
        14,
    ),
    (
        "rand_without_seed",
        "#declare X = rand(0);\n",
        "rand() of a stream that seed() never made",
        1,
        14,
    ),
    (
        "strcmp_number",
        "#declare X = strcmp(\"a\", 1);\n",
        "strcmp takes two strings",
        1,
        14,
    ),
    (
        "dimensions_of_float",
        "#declare X = dimensions(1);\n",
        "dimensions takes an array",
        1,
        25,
    ),
    (
        "inside_of_float",
        "#declare X = inside(1, <0, 0, 0>);\n",
        "inside() takes an object",
        1,
        21,
    ),
    (
        "min_extent_of_float",
        "#declare X = min_extent(1);\n",
        "min_extent takes an object",
        1,
        25,
    ),
    (
        "trace_of_float",
        "#declare X = trace(1, <0, 0, 0>, <1, 0, 0>);\n",
        "trace() takes an object",
        1,
        20,
    ),
    (
        "vstr_three_args",
        "#declare S = vstr(3, <1, 2, 3>, \",\");\n",
        "vstr takes 5 arguments",
        1,
        14,
    ),
    (
        "vstr_bad_types",
        "#declare S = vstr(3, <1, 2, 3>, 1, 0, 1);\n",
        "vstr(N, V, S, L, P): bad argument types",
        1,
        14,
    ),
    (
        "concat_too_long",
        "#declare S = \"0123456789abcdef\";\n#while (1)\n  #declare S = concat(S, S);\n#end\n",
        "concat: a string of more than 16 MB is refused",
        3,
        16,
    ),
    (
        "concat_number",
        "#declare S = concat(\"a\", 1);\n",
        "concat takes strings, got a float",
        1,
        14,
    ),
    (
        "substr_bad_args",
        "#declare S = substr(\"abc\", \"x\", 1);\n",
        "substr(S, P, L): bad arguments",
        1,
        14,
    ),
    (
        "substr_past_end",
        "#declare S = substr(\"abc\", 2, 5);\n",
        "substr: range beyond the end of the string",
        1,
        14,
    ),
    (
        "rgbf_three_components",
        "#declare C = rgbf <1, 0, 0>;\n",
        "rgbf needs 4 components, got 3",
        1,
        19,
    ),
    (
        "keyword_in_expression",
        "#declare A = 1 + sphere;\n",
        "expected an expression, found the keyword `sphere`",
        1,
        18,
    ),
    // expr.rs `parse_unary_for_color`: `rgb` before a string.
    (
        "rgb_of_string",
        "sphere { 0, 1\n  pigment { color rgb \"x\" }\n}\n",
        "expected a colour vector, found a string",
        2,
        23,
    ),
    // expr.rs `parse_declare`: `#declare A[i]` of a non-array, or past the array's size.
    (
        "declare_element_of_float",
        "#declare A = 1;\n#declare A[0] = 2;\n",
        "A is not an array",
        2,
        10,
    ),
    (
        "declare_element_out_of_range",
        "#declare A = array[2];\n#declare A[5] = 1;\n",
        "array index [5.0] out of range for A of size [2]",
        2,
        10,
    ),
    // expr.rs `parse_array`: a size out of range, no size; `parse_array_init`: too many
    // initialisers (the caret under the first one too many).
    (
        "array_size_zero",
        "#declare A = array[0];\n",
        "array size 0 is out of range (1 to 67108864)",
        1,
        20,
    ),
    (
        "array_without_size",
        "#declare A = array { 1, 2 };\n",
        "an array needs a size: array[N]",
        1,
        14,
    ),
    (
        "array_too_many_initialisers",
        "#declare A = array[2] { 1, 2, 3 };\n",
        "more than 2 initialisers in an array dimension",
        1,
        31,
    ),
    // parser.rs `nested`: nesting past 10000 levels, reached here through 60 parentheses a macro
    // level (the macro depth limit, 200, is not reached first).
    (
        "nesting_through_macros",
        "#macro D(N) ((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((D(N + 1))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))) #end\n#declare X = D(0);\n",
        "expressions or blocks nested more than 10000 deep",
        1,
        52,
    ),
    // parser.rs `directive`: `#else` and `#break` in a macro's body see only the macro's own
    // conditions (as POV-Ray's: "Mis-matched '#else'"; a `#break` outside the macro's loops ends
    // the macro, see `a_break_in_a_macro_ends_the_macro`).
    (
        "else_in_macro_without_if",
        "#macro M() #else #end\n#if (1)\n  M()\n#end\n",
        "#else without a matching #if",
        1,
        12,
    ),
    // parser.rs `raw`: an included file that ends inside a directive. The scene includes itself
    // (the scene file must be named `included_if_without_end.pov`); the caret is at the included
    // file's end.
    (
        "included_if_without_end",
        "#ifndef (Inner)\n  #declare Inner = 1;\n  #include \"included_if_without_end.pov\"\n#else\n  #if (1)\n#end\n",
        "end of included file inside a directive: a `#end` is missing",
        7,
        1,
    ),
    // parser.rs `next_block_word`: the end of the file where no `{` is textually left open (the
    // closing `}` was skipped by `#if (0)`); a token that is no keyword, in each block that uses it
    // (objects.rs `parse_object_modifiers` and `parse_light_modifiers`, scene.rs `parse_camera`,
    // `parse_fog`, `parse_sky_sphere` and `parse_global_settings`, textures.rs
    // `parse_texture_block_inner`, `parse_finish_block` and `parse_interior`).
    (
        "block_end_skipped",
        "sphere { 0, 1\n#if (0) } #end\n",
        "expected an object modifier or `}` in `sphere`, found the end of the file",
        3,
        1,
    ),
    (
        "block_wrong_token",
        "sphere { 0, 1 pigment { rgb 1 } 5 }\n",
        "expected an object modifier or `}` in `sphere`, found the number 5",
        1,
        33,
    ),
    (
        "camera_wrong_token",
        "camera { location -5*z 5 }\n",
        "expected a camera item or `}`, found the number 5",
        1,
        24,
    ),
    (
        "light_wrong_token",
        "light_source { 0, rgb 1 5 }\n",
        "expected a light modifier or `}`, found the number 5",
        1,
        25,
    ),
    (
        "global_settings_wrong_token",
        "global_settings { 5 }\n",
        "expected a global setting or `}`, found the number 5",
        1,
        19,
    ),
    (
        "finish_wrong_token",
        "sphere { 0, 1 finish { 5 } }\n",
        "expected a finish item or `}`, found the number 5",
        1,
        24,
    ),
    (
        "interior_wrong_token",
        "sphere { 0, 1 interior { 5 } }\n",
        "expected an interior item or `}`, found the number 5",
        1,
        26,
    ),
    (
        "texture_wrong_token",
        "sphere { 0, 1 texture { 5 } }\n",
        "expected pigment, finish, normal or `}` in texture, found the number 5",
        1,
        25,
    ),
    (
        "fog_wrong_token",
        "fog { 5 }\n",
        "expected a fog item or `}`, found the number 5",
        1,
        7,
    ),
    (
        "sky_sphere_wrong_token",
        "sky_sphere { 5 }\n",
        "expected pigment, a transform or `}` in sky_sphere, found the number 5",
        1,
        14,
    ),
    // parser.rs `lookup_at`: an element of an array of objects out of range, or never set.
    (
        "object_array_out_of_range",
        "#declare A = array[1] { sphere { 0, 1 } };\nA[3]\n",
        "array index [3.0] out of range for A of size [1]",
        2,
        1,
    ),
    (
        "object_array_unset",
        "#declare A = array[2];\n#declare A[0] = sphere { 0, 1 };\nA[1]\n",
        "element A[1.0] was never initialised",
        3,
        1,
    ),
    // parser.rs `directive`: `#else`/`#elseif` without `#if`, `#case`/`#range` outside `#switch`,
    // `#break` outside a loop, an unterminated `#read` (the caret is at the end of the file),
    // an unknown directive.
    (
        "else_without_if",
        "#else\n",
        "#else without a matching #if",
        1,
        1,
    ),
    (
        "elseif_without_if",
        "sphere { 0, 1 }\n#elseif (1)\n",
        "#elseif without a matching #if",
        2,
        1,
    ),
    (
        "case_outside_switch",
        "#case (1)\n",
        "#case outside a #switch",
        1,
        1,
    ),
    (
        "range_outside_switch",
        "#range (1, 2)\n",
        "#range outside a #switch",
        1,
        1,
    ),
    (
        "break_outside_loop",
        "#break\n",
        "#break outside #switch, #while or #for",
        1,
        1,
    ),
    (
        "unterminated_write",
        "#fopen F \"unterminated_write.txt\" write\n#write (F, 1\n",
        "expected",
        3,
        1,
    ),
    (
        "unknown_directive",
        "#declre A = 1;\n",
        "unknown directive #declre",
        1,
        1,
    ),
    // parser.rs `raw_ident` (from `#ifdef`) and `expect_identifier_name` (its callers' contexts).
    (
        "ifdef_of_number",
        "#ifdef (1)\n#end\n",
        "expected an identifier, found the number 1",
        1,
        9,
    ),
    (
        "ifdef_of_string",
        "#ifdef (\"A\")\n#end\n",
        "expected an identifier, found the string \"A\"",
        1,
        9,
    ),
    (
        "undef_of_number",
        "#undef 5\n",
        "expected an identifier after #undef",
        1,
        8,
    ),
    (
        "declare_of_number",
        "#declare 5 = 1;\n",
        "expected an identifier after #declare",
        1,
        10,
    ),
    (
        "fopen_of_number",
        "#fopen 5 \"x.txt\" read\n",
        "expected an identifier after #fopen",
        1,
        8,
    ),
    (
        "macro_name_number",
        "#macro 5() 1 #end\n",
        "expected an identifier as the macro name",
        1,
        8,
    ),
    (
        "macro_parameter_number",
        "#macro M(A, 1) A #end\n",
        "expected an identifier as a macro parameter",
        1,
        13,
    ),
    // parser.rs `end_directive` (the loop variable removed; caret at the `#end`) and `parse_for`
    // (a step of 0).
    (
        "for_variable_undefined",
        "#for (I, 1, 3)\n  #undef I\n#end\n",
        "#for variable I was undefined in the loop",
        3,
        1,
    ),
    (
        "for_step_zero",
        "#for (I, 1, 3, 0)\n#end\n",
        "#for with a step of 0 never ends",
        1,
        1,
    ),
    // parser.rs `skip`: the end of the file while skipping a false `#if` or a macro definition.
    (
        "skipped_if_without_end",
        "#if (0)\nsphere { 0, 1 }\n",
        "end of file while skipping: the `#end` of this directive is missing",
        1,
        1,
    ),
    (
        "macro_without_end",
        "#macro M()\nsphere { 0, 1 }\n",
        "end of file while skipping: the `#end` of this directive is missing",
        1,
        1,
    ),
    // parser.rs `define_macro`: a reserved word as the name; no comma between parameters.
    (
        "reserved_macro_name",
        "#macro box() 1 #end\n",
        "`box` is a reserved word and cannot name a macro",
        1,
        8,
    ),
    (
        "macro_parameter_semicolon",
        "#macro M(A; B) A #end\n",
        "expected `,` between macro parameters, found `;`",
        1,
        11,
    ),
    // parser.rs `call_macro`: no `(`, too many arguments, an empty argument that is not optional.
    (
        "macro_call_without_parens",
        "#macro M() 1 #end\n#declare X = M;\n",
        "expected `(` after macro name M",
        2,
        15,
    ),
    (
        "macro_too_many_args",
        "#macro M(A) A #end\n#declare X = M(1, 2);\n",
        "too many arguments to macro M (it takes 1)",
        2,
        19,
    ),
    (
        "macro_empty_argument",
        "#macro M(A, B) A #end\n#declare X = M(, 2);\n",
        "missing argument A of macro M",
        2,
        16,
    ),
    // parser.rs `include`: includes nested too deep (the scene, which must be named
    // `include_self.pov`, includes itself); parser.rs `find_readable`: a file outside the folders a
    // scene may read (an absolute path that exists on Unix systems).
    (
        "include_self",
        "#include \"include_self.pov\"\n",
        "includes nested more than 64 deep",
        1,
        1,
    ),
    (
        "include_outside_folder",
        "#include \"/etc/passwd\"\n",
        "refusing to read /etc/passwd: a scene may read only under its own folder",
        1,
        1,
    ),
    // objects.rs `parse_object_inner`: not an object (in `clipped_by`), `object { }` of a
    // non-object, of an undeclared name, of a non-identifier.
    (
        "clipped_by_number",
        "sphere { 0, 1 clipped_by { 5 } }\n",
        "expected an object, found the number 5",
        1,
        28,
    ),
    (
        "object_of_float",
        "#declare A = 1;\nobject { A }\n",
        "object { } needs an object identifier, `A` is a float",
        2,
        10,
    ),
    (
        "object_undeclared",
        "object { Thing }\n",
        "undeclared object identifier `Thing`",
        1,
        10,
    ),
    (
        "object_of_number",
        "object { 5 }\n",
        "expected an object identifier, found the number 5",
        1,
        10,
    ),
    // objects.rs `parse_object_modifiers`: an object identifier inside a primitive; `unknown_in`:
    // a keyword, or a declared identifier, that the block does not take.
    (
        "object_inside_primitive",
        "#declare S = sphere { 0, 1 }\nsphere { 0, 1 S }\n",
        "an object identifier `S` inside sphere: only CSG objects have children",
        2,
        15,
    ),
    (
        "keyword_not_allowed",
        "sphere { 0, 1 location 0 }\n",
        "`location` is not allowed in sphere",
        1,
        15,
    ),
    (
        "float_identifier_in_object",
        "#declare F = 1;\nsphere { 0, 1 F }\n",
        "a float identifier `F` is not allowed here in sphere",
        2,
        15,
    ),
    (
        "transform_body_keyword",
        "sphere { 0, 1 transform { pigment } }\n",
        "`pigment` is not allowed in transform {}",
        1,
        27,
    ),
    // objects.rs `try_parse_transform`: a matrix of 3 values, a singular matrix.
    (
        "matrix_three_values",
        "sphere { 0, 1 matrix <1, 2, 3> }\n",
        "matrix needs 12 values, got 3",
        1,
        15,
    ),
    (
        "matrix_singular",
        "sphere { 0, 1 matrix <0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0> }\n",
        "singular matrix",
        1,
        15,
    ),
    // objects.rs `parse_motion`: key times that decrease, no key, an infinite time (the message of
    // luz_math `Motion::new`).
    (
        "motion_times_decrease",
        "sphere { 0, 1 motion { 1 { translate x } 0 { translate y } } }\n",
        "motion key times must increase: 0 after 1",
        1,
        42,
    ),
    (
        "motion_no_keys",
        "sphere { 0, 1 motion { } }\n",
        "motion needs at least one key: `TIME { transformations }`",
        1,
        15,
    ),
    (
        "motion_infinite_time",
        "sphere { 0, 1 motion { 1e400 { translate x } } }\n",
        "the time of a motion key must be finite",
        1,
        15,
    ),
    // objects.rs `parse_transform_value` and `parse_transform_body`.
    (
        "transform_of_number",
        "sphere { 0, 1 transform 5 }\n",
        "expected `{` or a transform identifier after `transform`",
        1,
        25,
    ),
    (
        "transform_body_number",
        "sphere { 0, 1 transform { 5 } }\n",
        "expected a transformation or `}` in transform {}, found the number 5",
        1,
        27,
    ),
    // objects.rs `parse_polygon`: no closed sub-polygon of 3 points.
    (
        "polygon_no_sub_polygon",
        "polygon { 4, <0, 0>, <1, 0>, <0, 0>, <1, 1> }\n",
        "polygon has no sub-polygon of 3 or more points",
        1,
        1,
    ),
    // objects.rs `parse_mesh`: a missing OBJ or PLY file; a file that is not a good OBJ or PLY
    // (the scene reads itself, so it must be named `CASE.pov`: as OBJ, its commented-out `f` line
    // names vertices that do not exist; as PLY, it lacks the `ply` line); a mesh triangle's bad
    // item.
    (
        "obj_file_missing",
        "mesh { obj_file \"no_such_mesh.obj\" }\n",
        "cannot find OBJ file \"no_such_mesh.obj\"",
        1,
        17,
    ),
    (
        "ply_file_missing",
        "mesh { ply_file \"no_such_mesh.ply\" }\n",
        "cannot find PLY file \"no_such_mesh.ply\"",
        1,
        17,
    ),
    (
        "obj_file_bad_face",
        "mesh { obj_file \"obj_file_bad_face.pov\" }\n/*\nf 1 2 3\n*/\n",
        "face index 1 is outside the 0 vertices so far",
        1,
        17,
    ),
    (
        "ply_file_not_ply",
        "mesh { ply_file \"ply_file_not_ply.pov\" }\n",
        "not a PLY file (it does not start with a `ply` line)",
        1,
        17,
    ),
    (
        "mesh_triangle_number",
        "mesh { triangle { <0, 0, 0>, <1, 0, 0>, <0, 1, 0> 5 } }\n",
        "expected `texture` or `}` in a mesh triangle, found the number 5",
        1,
        51,
    ),
    // objects.rs `parse_count_list` (a negative count) and `parse_mesh2`: a texture_list entry
    // that is not a texture, bad face indices, normal and uv indices past their lists.
    // The carets are under the bad index.
    (
        "mesh2_negative_count",
        "mesh2 { vertex_vectors { -1 } }\n",
        "vertex_vectors: bad count -1",
        1,
        26,
    ),
    (
        "texture_list_pigment",
        "mesh2 { texture_list { 1, pigment { rgb 1 } } }\n",
        "expected `texture` in texture_list",
        1,
        27,
    ),
    (
        "face_index_fraction",
        "mesh2 { vertex_vectors { 3, <0, 0, 0>, <1, 0, 0>, <0, 1, 0> }\n  face_indices { 1, <0, 1, 1.5> } }\n",
        "face indices must be non-negative whole numbers",
        2,
        28,
    ),
    (
        "face_index_negative_with_texture",
        "mesh2 { vertex_vectors { 3, <0, 0, 0>, <1, 0, 0>, <0, 1, 0> }\n  face_indices { 1, <0, -1, 2>, 0 } }\n",
        "negative face index",
        2,
        25,
    ),
    (
        "face_index_negative_expression",
        "mesh2 { vertex_vectors { 3, <0, 0, 0>, <1, 0, 0>, <0, 1, 0> }\n  face_indices { 1, <0, 1, 2> - 3 } }\n",
        "negative face index",
        2,
        21,
    ),
    (
        "mesh2_normal_index_past",
        "mesh2 { vertex_vectors { 3, <0, 0, 0>, <1, 0, 0>, <0, 1, 0> }\n  normal_vectors { 1, <0, 0, 1> }\n  face_indices { 1, <0, 1, 2> }\n  normal_indices { 1, <0, 0, 5> } }\n",
        "mesh2 normal index past the normals",
        1,
        1,
    ),
    (
        "mesh2_uv_index_past",
        "mesh2 { vertex_vectors { 3, <0, 0, 0>, <1, 0, 0>, <0, 1, 0> }\n  uv_vectors { 1, <0, 0> }\n  face_indices { 1, <0, 1, 2> }\n  uv_indices { 1, <0, 0, 5> } }\n",
        "mesh2 uv index past the uv_vectors",
        1,
        1,
    ),
    // objects.rs `skip_rest_of_block` (the caret under the `{` left open).
    (
        "object_radiosity_never_closed",
        "sphere { 0, 1 radiosity {\n",
        "end of file inside radiosity { }: a `}` is missing: this `{` is never closed",
        1,
        25,
    ),
    // objects.rs `parse_object_photons`: the block left open.
    (
        "photons_never_closed",
        "sphere { 0, 1 photons {\n",
        "expected a photons setting or `}`, found the end of the file: this `{` is never closed",
        1,
        23,
    ),
    // objects.rs `parse_material`: no `{`, a bad item.
    (
        "material_of_number",
        "sphere { 0, 1 material 5 }\n",
        "expected `{` after material",
        1,
        24,
    ),
    (
        "material_body_number",
        "sphere { 0, 1 material { 5 } }\n",
        "expected texture, interior or `}` in material, found the number 5",
        1,
        26,
    ),
    // textures.rs `parse_default`, `skip_texture_pattern` and `parse_normal_block` (the end of the
    // file: the caret is there), `parse_pigment_body_inner`, `parse_color_map` and
    // `parse_pigment_map`.
    (
        "default_number",
        "#default { 5 }\n",
        "expected texture, pigment, finish or normal in #default, found the number 5",
        1,
        12,
    ),
    (
        "patterned_texture_never_closed",
        "sphere { 0, 1 texture { checker texture { pigment { rgb 1 } }\n",
        "in a patterned texture, found the end of the file: this `{` is never closed",
        1,
        23,
    ),
    (
        "rainbow_arc_smaller_than_falloff",
        "rainbow { angle 40 width 5 direction z arc_angle 30 falloff_angle 60 }\n",
        "the rainbow's arc_angle is smaller than its falloff_angle",
        1,
        53,
    ),
    (
        "rainbow_falloff_out_of_range",
        "rainbow { angle 40 width 5 direction z falloff_angle 400 }\n",
        "the rainbow's falloff_angle must be from 0 to 360 degrees",
        1,
        54,
    ),
    (
        "material_map_never_closed",
        "sphere { 0, 1 texture { material_map { png \"x.png\" texture { pigment { rgb 1 } }\n",
        "end of file inside material_map { }: a `}` is missing: this `{` is never closed",
        1,
        38,
    ),
    (
        "image_pattern_with_an_image_map_modifier",
        "sphere { 0, 1 pigment { image_pattern { png \"x.png\" filter all 0.5 } } }\n",
        "`filter` is not an image_pattern modifier (map_type, interpolate, once, gamma, use_color, use_index, use_alpha)",
        1,
        53,
    ),
    (
        "sum_without_its_variable",
        "#declare F = function { sum(1, 2, 3, x) }\nsphere { 0, 1 }\n",
        "`sum` takes a new variable's name first (`sum(i, 1, 10, i*x)`), found the number 1",
        1,
        29,
    ),
    (
        "prod_with_three_arguments",
        "#declare F = function { prod(i, 2, 3) }\nsphere { 0, 1 }\n",
        "`prod` takes 4 arguments: a variable, its first and last values, and what to multiply",
        1,
        25,
    ),
    (
        "facets_in_a_pigment",
        "sphere { 0, 1 pigment { facets } }\n",
        "facets is a normal pattern only (as in POV-Ray)",
        1,
        25,
    ),
    (
        "size_without_facets",
        "sphere { 0, 1 normal { bumps size 2 } }\n",
        "`size` goes only with facets",
        1,
        30,
    ),
    (
        "bump_map_with_use_alpha",
        "sphere { 0, 1 normal { bump_map { png \"x.png\" use_alpha } } }\n",
        "`use_alpha` is not a bump_map modifier (map_type, interpolate, once, gamma, bump_size, use_color, use_index)",
        1,
        47,
    ),
    (
        "patterned_texture_without_textures",
        "sphere { 0, 1 texture { checker scale 2 } }\n",
        "a patterned texture needs its textures",
        1,
        25,
    ),
    // textures.rs `parse_object_pattern` and `parse_slope`: the object pattern's object and
    // entries, a slope block's direction, `altitude` with `point_at`, two zero vectors, the
    // block's end.
    (
        "object_pattern_without_object",
        "sphere { 0, 1 pigment { object { } } }\n",
        "the object pattern needs an object: `object { OBJECT [ENTRY, ENTRY] }`",
        1,
        34,
    ),
    (
        "object_pattern_colour_first",
        "sphere { 0, 1 pigment { object { rgb 1 } } }\n",
        "the object pattern needs an object first, found `rgb`",
        1,
        34,
    ),
    (
        "object_pattern_texture_in_pigment",
        "sphere { 0, 1 pigment { object { sphere { 0, 1 } texture { } } } }\n",
        "texture entries of an object pattern belong in a texture",
        1,
        50,
    ),
    (
        "object_pattern_three_entries",
        "sphere { 0, 1 pigment { object { sphere { 0, 1 } rgb 1, rgb 0, rgb 1 } } }\n",
        "expected `}` after the object pattern's two entries, found `rgb`",
        1,
        64,
    ),
    (
        "slope_block_without_direction",
        "sphere { 0, 1 pigment { slope { } } }\n",
        "a slope block needs its direction",
        1,
        33,
    ),
    (
        "slope_altitude_with_point_at",
        "sphere { 0, 1 pigment { slope { point_at <0, 5, 0> altitude y } } }\n",
        "`altitude` cannot be used with `point_at` in a slope pattern",
        1,
        52,
    ),
    (
        "slope_zero_vectors",
        "sphere { 0, 1 pigment { slope { 0 } } }\n",
        "the slope pattern needs a slope or altitude vector of non-zero length",
        1,
        25,
    ),
    // function.rs: `slope` (or `aoi`) in a pattern function, which POV-Ray refuses.
    (
        "slope_in_a_pattern_function",
        "#declare F = function { pattern { slope y } }\n",
        "`slope` and `aoi` need a surface: they cannot be used in a pattern function",
        1,
        25,
    ),
    (
        "slope_block_not_closed",
        "sphere { 0, 1 pigment { slope { y, 0, 1 x } } }\n",
        "expected `}` to close the slope block, found `x`",
        1,
        41,
    ),
    (
        "normal_never_closed",
        "sphere { 0, 1 normal { bumps 0.5\n",
        "end of file inside normal { }: a `}` is missing: this `{` is never closed",
        1,
        22,
    ),
    (
        "pigment_string",
        "sphere { 0, 1 pigment { rgb 1 \"x\" } }\n",
        "expected a pigment modifier or `}`, found the string \"x\"",
        1,
        31,
    ),
    (
        "color_map_number",
        "sphere { 0, 1 pigment { gradient x color_map { 5 } } }\n",
        "expected `[` or `}` in a colour map, found the number 5",
        1,
        48,
    ),
    (
        "pigment_map_number",
        "sphere { 0, 1 pigment { gradient x pigment_map { 5 } } }\n",
        "expected `[` or `}` in a pigment map",
        1,
        50,
    ),
    // scene.rs `parse_scene`: a token that starts no scene item; an identifier that is no scene
    // item.
    (
        "scene_item_number",
        "sphere { 0, 1 }\n5\n",
        "expected a scene item (object, camera, light_source, ...), found the number 5",
        2,
        1,
    ),
    (
        "pigment_standing_alone",
        "#declare P = pigment { rgb 1 }\nP\n",
        "a pigment identifier `P` cannot stand alone in a scene",
        2,
        1,
    ),
    // scene.rs `parse_fog`, `parse_global_settings` and `parse_camera` (shutter times and samples,
    // `look_at` at the location: the message of `CameraBuilder::look_at`).
    (
        "fog_distance_zero",
        "fog { distance 0 rgb 1 }\n",
        "a fog needs a distance greater than 0",
        1,
        1,
    ),
    (
        "max_trace_level_zero",
        "global_settings { max_trace_level 0 }\n",
        "max_trace_level must be between 1 and 256",
        1,
        35,
    ),
    (
        "shutter_backwards",
        "camera { shutter 1, 0.5 }\n",
        "shutter 1, 0.5: the closing time must not come before the opening time",
        1,
        18,
    ),
    (
        "shutter_samples_zero",
        "camera { shutter_samples 0 }\n",
        "shutter_samples must be between 1 and 4096",
        1,
        26,
    ),
    (
        "look_at_location",
        "camera { location <1, 2, 3> look_at <1, 2, 3> }\n",
        "look_at is the camera's location",
        1,
        37,
    ),
    // images.rs `parse_image_map`: a bad token, a gamma of 0 (both before the file is looked for),
    // a file that is no image (the scene reads itself: it must be named `image_not_png.pov`).
    (
        "image_map_number",
        "sphere { 0, 1 pigment { image_map { png \"x.png\" 5 } } }\n",
        "expected an image_map modifier or `}`, found the number 5",
        1,
        49,
    ),
    (
        "image_gamma_zero",
        "sphere { 0, 1 pigment { image_map { png \"x.png\" gamma 0 } } }\n",
        "an image's gamma must be positive",
        1,
        55,
    ),
    (
        "image_not_png",
        "sphere { 0, 1 pigment { image_map { png \"image_not_png.pov\" } } }\n",
        "cannot read image \"image_not_png.pov\": cannot decode PNG",
        1,
        41,
    ),
    // function.rs `fexpr_primary`: a string in a function, an undeclared name, a bad token.
    (
        "function_of_string",
        "#declare S = \"a\";\n#declare F = function { x + S }\n",
        "a string cannot be used in a function",
        2,
        29,
    ),
    (
        "function_undeclared",
        "#declare F = function { x + Thing }\n",
        "undeclared identifier `Thing` in a function",
        1,
        29,
    ),
    (
        "function_bad_token",
        "#declare F = function { x + ) }\n",
        "expected a function expression, found `)`",
        1,
        29,
    ),
    // function.rs: built-ins' argument counts, internal() numbers, calls without
    // arguments, members of vector functions.
    (
        "function_uv_with_own_parameters",
        "#declare F = function(a) { a + v }\n",
        "undeclared identifier `v` in a function",
        1,
        32,
    ),
    (
        "function_builtin_count",
        "#declare F = function { sin(x, y) }\n",
        "`sin` takes 1 arguments, not 2",
        1,
        25,
    ),
    (
        "function_internal_number",
        "#declare F = function { internal(200) }\n",
        "internal() takes the number of one of POV-Ray's internal functions",
        1,
        25,
    ),
    (
        "function_call_without_arguments",
        "#declare G = function { x }\n#declare F = function { G + 1 }\n",
        "a function is called with its arguments in parentheses",
        2,
        25,
    ),
    (
        "function_bad_member",
        "#declare P = function { pigment { rgb 1 } }\n#declare F = function { P(x, y, z).q }\n",
        "expected a member (x, y, z, t, u, v, red, green, blue, filter, transmit, gray)",
        2,
        36,
    ),
    // textures.rs `parse_warp`: the warp's kind, a repeat's one axis.
    (
        "warp_unknown",
        "sphere { 0, 1 pigment { checker warp { twist 2 } } }\n",
        "`twist` is not a warp",
        1,
        40,
    ),
    (
        "warp_repeat_two_axes",
        "sphere { 0, 1 pigment { checker warp { repeat <1, 1, 0> } } }\n",
        "a repeat warp repeats along one axis only",
        1,
        47,
    ),
    // objects.rs `parse_height_field`: the image file, the function's grid.
    (
        "height_field_missing_image",
        "height_field { png \"nowhere.png\" }\n",
        "cannot find image file \"nowhere.png\"",
        1,
        20,
    ),
    (
        "height_field_bad_grid",
        "height_field { function 1, 8 { x } }\n",
        "a height field's function grid is 2 to 65536 points a side",
        1,
        25,
    ),
    (
        "height_field_not_an_image",
        "height_field { png \"height_field_not_an_image.pov\" }\n",
        "cannot read height field image",
        1,
        20,
    ),
    // objects.rs `parse_isosurface`: the function first, a container's kind.
    (
        "isosurface_without_function",
        "isosurface { sphere { 0, 1 } }\n",
        "an isosurface starts with `function { ... }`",
        1,
        14,
    ),
    (
        "isosurface_bad_function",
        "isosurface { function { x * } }\n",
        "expected a function expression, found `}`",
        1,
        29,
    ),
    (
        "isosurface_bad_container",
        "isosurface { function { x } contained_by { cone { 0, 1, y, 0 } } }\n",
        "an isosurface is contained by a `box` or a `sphere`",
        1,
        44,
    ),
    // julia.rs `parse_julia`: a colour for the 4D parameter, a zero slice normal or
    // one without t, a quaternion function other than sqr and cube, too many
    // iterations, `pwr` without its parentheses.
    (
        "julia_colour_parameter",
        "julia_fractal { rgb <1, 0, 0> }\n",
        "a julia_fractal's parameter is a 4D vector <x, y, z, t>",
        1,
        17,
    ),
    (
        "julia_zero_slice",
        "julia_fractal { <0, 0, 0, 0>\n  slice <0, 0, 0, 0>, 0 }\n",
        "a julia_fractal's slice normal is zero",
        2,
        9,
    ),
    (
        "julia_slice_without_t",
        "julia_fractal { <0, 0, 0, 0> slice <0, 1, 0, 0>, 0 }\n",
        "a julia_fractal's slice normal has a zero t component",
        1,
        36,
    ),
    (
        "julia_quaternion_function",
        "julia_fractal { <0, 0, 0, 0> max_iteration 5 sin quaternion }\n",
        "a quaternion julia_fractal takes only `sqr` or `cube`, found `sin`",
        1,
        46,
    ),
    (
        "julia_too_many_iterations",
        "julia_fractal { <0, 0, 0, 0> max_iteration 1e9 }\n",
        "a julia_fractal's max_iteration is at most 1000000",
        1,
        44,
    ),
    (
        "julia_pwr_without_parentheses",
        "julia_fractal { <0, 0, 0, 0> hypercomplex pwr 2, 1 }\n",
        "expected `(` after pwr",
        1,
        47,
    ),
    // textures.rs fractal, tiling and pavement checks (`fractal_modifier`, `check_pavement`).
    (
        "fractal_magnet_type",
        "sphere { 0, 1 pigment { magnet 3 mandel 10 } }\n",
        "magnet pattern type 3: the types are 1 and 2",
        1,
        32,
    ),
    (
        "fractal_magnet_kind",
        "sphere { 0, 1 pigment { magnet 1 spotted 10 } }\n",
        "a magnet pattern is `magnet 1|2 mandel ITERATIONS`",
        1,
        34,
    ),
    (
        "fractal_interior_type",
        "sphere { 0, 1 pigment { mandel 10 interior 7, 1 } }\n",
        "fractal interior type 7: the types are 0 to 6",
        1,
        44,
    ),
    (
        "fractal_exterior_type",
        "sphere { 0, 1 pigment { julia <0, 1>, 10 exterior -1, 1 } }\n",
        "fractal exterior type -1: the types are 0 to 8",
        1,
        51,
    ),
    (
        "fractal_magnet_exponent",
        "sphere { 0, 1 pigment { magnet 1 mandel 10 exponent 3 } }\n",
        "`exponent` is only for the mandel and julia patterns",
        1,
        53,
    ),
    (
        "interior_outside_fractal",
        "sphere { 0, 1 pigment { bozo interior 1, 1 } }\n",
        "`interior` is only for the mandel, julia, magnet and pavement patterns",
        1,
        30,
    ),
    (
        "tiling_number",
        "sphere { 0, 1 pigment { tiling 28 } }\n",
        "tiling 28: POV-Ray's tilings are numbered 1 to 27",
        1,
        32,
    ),
    (
        "pavement_sides",
        "sphere { 0, 1 pigment { pavement number_of_sides 5 } }\n",
        "pavement number_of_sides 5: it must be 3, 4 or 6",
        1,
        50,
    ),
    (
        "pavement_tiles",
        "sphere { 0, 1 normal { pavement 0.5 number_of_sides 6 number_of_tiles 6 } }\n",
        "pavement number_of_tiles 6: with 6 sides it must be 1 to 5",
        1,
        71,
    ),
    (
        "pavement_pattern",
        "sphere { 0, 1 pigment { pavement pattern 3 number_of_sides 4 number_of_tiles 3 } }\n",
        "pavement pattern 3: 3 tiles of 4 sides have patterns 1 to 2",
        1,
        42,
    ),
];

/// (name, files written next to the scene first as (file name, text), scene text, expected
/// message part, file the error is located in, line, column of the error).
#[allow(clippy::type_complexity)]
pub const MORE_CASES_WITH_FILES: &[(&str, &[(&str, &str)], &str, &str, &str, usize, usize)] = &[
    // parser.rs `include`: a lexical error in an included file (located in that file).
    (
        "included_lex_error",
        &[(
            "included_lex_error.inc",
            "#declare S = 1;\n#declare T = \"open;\n",
        )],
        "#include \"included_lex_error.inc\"\n",
        "unterminated string",
        "included_lex_error.inc",
        2,
        14,
    ),
    // parser.rs `next_block_word`: a block opened in an included file and never closed: the
    // caret under its `{` in the include file.
    (
        "included_block_never_closed",
        &[("included_block_never_closed.inc", "sphere { 0, 1\n")],
        "#include \"included_block_never_closed.inc\"\n",
        "this `{` is never closed",
        "included_block_never_closed.inc",
        1,
        8,
    ),
];
