use std::path::Path;

use urkin_export::Format;

#[test]
fn format_from_path_reads_the_extension() {
    let cases = [
        ("out/a.csv", Some(Format::Csv)),
        ("a.CSV", Some(Format::Csv)),
        ("/tmp/x.parquet", Some(Format::Parquet)),
        ("run.mcap", Some(Format::Mcap)),
        ("prog.script", Some(Format::UrScript)),
        ("prog.urscript", Some(Format::UrScript)),
        ("prog.UrScript", Some(Format::UrScript)),
        ("a.csv.gz", None),
        ("noext", None),
        ("dir.csv/", Some(Format::Csv)),
        (".csv", None),
    ];
    for (path, expected) in cases {
        assert_eq!(Format::from_path(Path::new(path)), expected, "{path}");
    }
}

#[test]
fn format_from_name_and_back() {
    for (name, expected) in [
        ("csv", Format::Csv),
        ("Parquet", Format::Parquet),
        ("mcap", Format::Mcap),
        ("urscript", Format::UrScript),
        ("script", Format::UrScript),
    ] {
        assert_eq!(Format::from_name(name), Some(expected), "{name}");
    }
    assert_eq!(Format::from_name("json"), None);
    assert_eq!(Format::from_name(""), None);
    for f in Format::ALL {
        assert_eq!(Format::from_name(f.name()), Some(f));
        assert_eq!(Format::from_name(&f.to_string()), Some(f));
        let file = format!("x.{}", f.extension());
        assert_eq!(Format::from_path(Path::new(&file)), Some(f));
    }
}
