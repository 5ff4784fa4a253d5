//! `hyrecro serve FILE.rrd` without a browser (the browser test is
//! tests/browser/serve_check.py, run by .ci/run): it prints one URL on
//! loopback that opens the recording, the page is Rerun's web viewer from
//! the binary, and a file that is no recording is refused with exit 1
//! before anything is served.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Command, Stdio};

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn serve_prints_a_loopback_url_and_serves_the_viewer_and_refuses_a_bad_file() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("climb.rrd");
    let structure = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/structures/example2.toml"
    );
    let status = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .args([
            "climb",
            "--quiet",
            "--no-gravity",
            "--structure",
            structure,
            "--out",
        ])
        .arg(dir.path().join("climb.json"))
        .arg("--save")
        .arg(&rrd)
        .status()
        .unwrap();
    assert!(status.success());
    let (port, grpc) = (free_port(), free_port());
    let mut child = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .arg("serve")
        .arg(&rrd)
        .args([
            "--quiet",
            "--port",
            &port.to_string(),
            "--grpc-port",
            &grpc.to_string(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let expected = format!("http://127.0.0.1:{port}/?url=rerun%2Bhttp://127.0.0.1:{grpc}/proxy");
    assert_eq!(line.trim(), expected);
    let mut http = TcpStream::connect(("127.0.0.1", port)).unwrap();
    write!(http, "GET / HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n").unwrap();
    let mut page = String::new();
    http.read_to_string(&mut page).unwrap();
    assert!(
        page.starts_with("HTTP/1.") && page.contains(" 200 "),
        "{}",
        &page[..page.len().min(200)]
    );
    assert!(page.contains("Rerun"), "the web viewer's page");
    TcpStream::connect(("127.0.0.1", grpc)).expect("the gRPC server listens on loopback");
    child.kill().unwrap();
    child.wait().unwrap();
    // Not a recording: refused, naming the file, nothing served.
    let bad = dir.path().join("bad.rrd");
    std::fs::write(&bad, b"not a recording").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_hyrecro"))
        .arg("serve")
        .arg(&bad)
        .args([
            "--port",
            &free_port().to_string(),
            "--grpc-port",
            &free_port().to_string(),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.rrd"), "{err}");
    assert!(out.stdout.is_empty(), "no URL for a bad file");
}
