//! Profiles: the built-ins load, bad configuration is rejected with an
//! error naming the field and the value (and the file).

use telehand_link_emulator::{Distribution, Error, LossConfig, Profile};

fn err(toml: &str) -> String {
    match Profile::from_toml_str(toml) {
        Ok(p) => panic!("accepted {toml:?}: {p:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn builtin_profiles_load() {
    for name in Profile::builtin_names() {
        let p = Profile::builtin(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(p.name, name);
        // Round trip through TOML.
        assert_eq!(Profile::from_toml_str(&p.to_toml_string()).unwrap(), p);
    }
    let g = Profile::builtin("5g").unwrap();
    assert_eq!(g.delay.distribution, Distribution::Normal);
    assert_eq!(g.delay.mean_ms, 20.0);
    assert!((g.delay.jitter_ms - 5.0 / 2f64.sqrt()).abs() < 1e-6);
    assert!(g.delay.fifo);
    assert_eq!(g.loss, LossConfig::Random { probability: 0.001, correlation: 0.0 });
    let w = Profile::builtin("wan-lossy").unwrap();
    assert!((w.loss.stationary_loss_rate() - 0.0171).abs() < 1e-3);
    assert_eq!(Profile::builtin("ideal").unwrap().loss, LossConfig::None);
}

#[test]
fn unknown_profile_is_rejected() {
    let e = Profile::builtin("6g").unwrap_err();
    assert!(matches!(e, Error::UnknownProfile { .. }));
    let s = e.to_string();
    assert!(s.contains("6g") && s.contains("5g") && s.contains("satellite"), "{s}");
}

#[test]
fn negative_delay_is_rejected() {
    let s = err("[delay]\nmean_ms = -5.0");
    assert!(s.contains("delay.mean_ms") && s.contains("-5"), "{s}");
    let s = err("[delay]\nmean_ms = 5.0\njitter_ms = -1.0");
    assert!(s.contains("delay.jitter_ms"), "{s}");
    let s = err("[delay]\nmin_ms = nan");
    assert!(s.contains("delay.min_ms") && s.contains("NaN"), "{s}");
    let s = err("[delay]\ndistribution = \"trace\"\nsamples_ms = [1.0, -2.0]");
    assert!(s.contains("samples_ms[1]") && s.contains("-2"), "{s}");
}

#[test]
fn probabilities_outside_unit_interval_are_rejected() {
    for (toml, field) in [
        ("[loss]\nmodel = \"random\"\nprobability = 1.5", "loss.probability"),
        ("[loss]\nmodel = \"random\"\nprobability = 0.1\ncorrelation = -0.1", "loss.correlation"),
        ("[loss]\nmodel = \"gilbert-elliott\"\np = 0.1\nr = 2.0\none_minus_h = 1.0", "loss.r"),
        ("[loss]\nmodel = \"gilbert-elliott\"\np = -0.1\nr = 0.5\none_minus_h = 1.0", "loss.p"),
        ("[loss]\nmodel = \"gilbert-elliott\"\np = 0.1\nr = 0.5\none_minus_h = 1.1", "loss.one_minus_h"),
        ("[loss]\nmodel = \"gilbert-elliott\"\np = 0.1\nr = 0.5\none_minus_h = 1\none_minus_k = 3", "loss.one_minus_k"),
        ("[duplicate]\nprobability = 1.01", "duplicate.probability"),
        ("[corrupt]\nprobability = -1", "corrupt.probability"),
        ("[delay]\nfifo = false\n[reorder]\nprobability = 7", "reorder.probability"),
        ("[delay]\ncorrelation = 1.5", "delay.correlation"),
    ] {
        let s = err(toml);
        assert!(s.contains(field) && s.contains("[0, 1]"), "{field}: {s}");
    }
}

#[test]
fn inconsistent_configuration_is_rejected() {
    let s = err("[reorder]\nprobability = 0.1");
    assert!(s.contains("fifo"), "{s}");
    let s = err("[delay]\nfifo = false\n[reorder]\nprobability = 0.1\ngap = 0");
    assert!(s.contains("reorder.gap"), "{s}");
    let s = err("queue_limit = 0");
    assert!(s.contains("queue_limit"), "{s}");
    let s = err("[delay]\ndistribution = \"empirical\"");
    assert!(s.contains("samples_ms"), "{s}");
    let s = err("[delay]\ndistribution = \"normal\"\nsamples_ms = [1.0]");
    assert!(s.contains("only `empirical` and `trace`"), "{s}");
    let s = err("[delay]\ndistribution = \"trace\"\nsamples_ms = [1.0]\ncorrelation = 0.5");
    assert!(s.contains("delay.correlation"), "{s}");
}

#[test]
fn unknown_fields_and_names_are_rejected() {
    let s = err("[delay]\nmean = 5.0");
    assert!(s.contains("mean"), "{s}");
    let s = err("[delay]\ndistribution = \"lognormal\"");
    assert!(s.contains("lognormal"), "{s}");
    let s = err("[loss]\nmodel = \"gemodel\"");
    assert!(s.contains("gemodel"), "{s}");
    let s = err("[loss]\nmodel = \"random\"\nprobability = 0.1\nh = 0.3");
    assert!(s.contains('h'), "{s}");
    let s = err("latency = 3");
    assert!(s.contains("latency"), "{s}");
}

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("telehand-link-emulator-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn file_errors_name_the_file() {
    let d = temp_dir("bad");
    let f = d.join("bad.toml");
    std::fs::write(&f, "[loss]\nmodel = \"random\"\nprobability = 2.0\n").unwrap();
    let s = Profile::from_file(&f).unwrap_err().to_string();
    assert!(s.contains("bad.toml") && s.contains("loss.probability"), "{s}");
    let s = Profile::from_file(d.join("missing.toml")).unwrap_err().to_string();
    assert!(s.contains("missing.toml"), "{s}");
}

#[test]
fn empirical_from_csv_file() {
    let d = temp_dir("csv");
    std::fs::write(d.join("delays.csv"), "seq,delay_ms\n0,10.5\n1,12.0\n# comment\n\n2,11.0\n").unwrap();
    std::fs::write(d.join("measured.toml"), "[delay]\ndistribution = \"empirical\"\ncsv = \"delays.csv\"\n").unwrap();
    let p = Profile::from_file(d.join("measured.toml")).unwrap();
    assert_eq!(p.name, "measured");
    assert_eq!(p.delay.samples_ms, vec![10.5, 12.0, 11.0]);
    std::fs::write(d.join("delays.csv"), "delay_ms\n10\nabc\n").unwrap();
    let s = Profile::from_file(d.join("measured.toml")).unwrap_err().to_string();
    assert!(s.contains("delays.csv") && s.contains("line 3") && s.contains("abc"), "{s}");
}
