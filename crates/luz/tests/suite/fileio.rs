//! POV-Ray's user files (`#fopen`, `#write`, `#read`, `#fclose`) against
//! POV-Ray 3.7 in the same run: the bytes a scene writes, and what it reads
//! back, looping while the file is `defined`.

use crate::common::{povray_binary, run, scratch, stderr};

/// A scene that writes strings, floats (C's `%g`: six significant digits,
/// exponents) and vectors of 2 to 4 components, appends a line, then reads
/// the values back one by one until the file ends and prints them.
const SCENE: &str = r#"#version 3.7;
#fopen Out "written.txt" write
#write (Out, "\"a string\",", 1/3, ",", -2.5, ",", 1234567, ",", 0.00001234, ",\n")
#write (Out, <1, 2.5>, ",", <1, -2, 3>, ",", <0.5, 1, 2, 3>, "\n")
#fclose Out
#fopen More "written.txt" append
#write (More, 42, "\n")
#fclose More
#fopen In "written.txt" read
#declare N = 0;
#while (defined(In))
  #undef V
  #read (In, V)
  #if (defined(In))
    #declare N = N + 1;
  #end
#end
#read_done
camera { location -5*z look_at 0 }
sphere { 0, 1 pigment { rgb 1 } }
"#;

/// The same file, byte for byte, and the same number of values read back
/// (5, 3 and 1 on the three lines; the last, followed by the file's end, closes the file as it is read, so the loop counts 8), as POV-Ray.
#[test]
fn user_files_match_povray() {
    let Some(povray) = povray_binary() else {
        return;
    };
    let dir = scratch("fileio-povray");
    let scene = SCENE.replace(
        "#read_done\n",
        "#debug concat(\"read \", str(N, 0, 0), \"\\n\")\n",
    );
    std::fs::write(dir.join("io.pov"), &scene).unwrap();
    let o = std::process::Command::new(&povray)
        .current_dir(&dir)
        .args(["+Iio.pov", "-O/dev/null", "+W8", "+H8", "-D"])
        .output()
        .expect("povray runs");
    let pov_text = String::from_utf8_lossy(&o.stderr).into_owned();
    let pov_file = std::fs::read(dir.join("written.txt")).expect("POV-Ray wrote the file");
    std::fs::remove_file(dir.join("written.txt")).unwrap();
    let out = dir.join("io.png");
    let o = run(&[
        "render",
        dir.join("io.pov").to_str().unwrap(),
        "--width",
        "8",
        "--height",
        "8",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let luz_file = std::fs::read(dir.join("written.txt")).expect("luz wrote the file");
    assert_eq!(
        String::from_utf8_lossy(&luz_file),
        String::from_utf8_lossy(&pov_file)
    );
    let read = |t: &str| {
        t.lines()
            .find_map(|l| l.trim().strip_prefix("read ").map(str::to_string))
            .unwrap_or_default()
    };
    assert_eq!(read(&stderr(&o)), read(&pov_text), "POV-Ray: {pov_text}");
    assert_eq!(read(&pov_text), "8");
}
