//! `hyrecro serve FILE.rrd`: the recording in a browser. Rerun's web viewer
//! (its HTML, JS and Wasm embedded in this binary by the `rerun` crate's
//! `web_viewer` feature: nothing is downloaded at run time) is served over
//! HTTP, and the recording over Rerun's gRPC proxy, both on `--bind`
//! (loopback by default); one URL opens the recording. Ctrl-C stops both.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use rerun::sink::LogSink;

/// Options of `serve`.
#[derive(Debug, Clone, Args)]
pub struct ServeArgs {
    /// The recording (.rrd) to serve.
    #[arg(value_name = "FILE.rrd")]
    pub file: PathBuf,
    /// The address both servers listen on (the default keeps them to this
    /// machine; 0.0.0.0 opens them to the network).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1")]
    pub bind: String,
    /// The web viewer's HTTP port.
    #[arg(long, value_name = "PORT", default_value_t = 9090)]
    pub port: u16,
    /// The port of Rerun's gRPC server, which streams the recording to the page.
    #[arg(long, value_name = "PORT", default_value_t = 9876)]
    pub grpc_port: u16,
    /// Print only the URL.
    #[arg(short, long)]
    pub quiet: bool,
}

/// The URL that opens the recording served at `grpc` in the viewer at
/// `web` (both `host:port`).
pub fn viewer_url(web: &str, grpc: &str) -> String {
    format!("http://{web}/?url=rerun%2Bhttp://{grpc}/proxy")
}

/// Reads every message of `path`; `Err` naming the file when it is no
/// recording (before anything is served).
fn messages(path: &Path) -> Result<Vec<rerun::log::LogMsg>> {
    let file = std::fs::File::open(path).map_err(|e| hyrecro::Error::io(path, e))?;
    let mut out = Vec::new();
    for msg in
        rerun::external::re_log_encoding::DecoderApp::decode_lazy(std::io::BufReader::new(file))
    {
        out.push(msg.with_context(|| format!("{}: not a Rerun recording (.rrd)", path.display()))?);
    }
    if out.is_empty() {
        bail!("{}: the recording holds no message", path.display());
    }
    Ok(out)
}

/// Serves `file` until the process is stopped.
pub fn run_serve(args: &ServeArgs) -> Result<()> {
    let msgs = messages(&args.file)?;
    serve_messages(msgs, &args.bind, args.port, args.grpc_port, args.quiet)
}

/// Serves the recording `file` as `run_serve` does (for `--serve`).
pub fn serve_file(file: &Path, bind: &str, port: u16, grpc_port: u16) -> Result<()> {
    serve_messages(messages(file)?, bind, port, grpc_port, false)
}

fn serve_messages(
    msgs: Vec<rerun::log::LogMsg>,
    bind: &str,
    port: u16,
    grpc_port: u16,
    quiet: bool,
) -> Result<()> {
    let ip: std::net::IpAddr = bind
        .parse()
        .with_context(|| format!("invalid `--bind`: `{bind}` is not an IP address"))?;
    // Both ports free before either server starts: a clear error, not a
    // server thread that fails in the background.
    for (flag, p) in [("--port", port), ("--grpc-port", grpc_port)] {
        std::net::TcpListener::bind((ip, p))
            .with_context(|| format!("invalid `{flag}`: {bind}:{p} cannot be bound"))?;
    }
    let options = rerun::ServerOptions {
        playback_behavior: rerun::PlaybackBehavior::OldestFirst,
        ..Default::default()
    };
    let sink = rerun::grpc_server::GrpcServerSink::new(bind, grpc_port, options)
        .with_context(|| format!("invalid `--bind`: `{bind}`"))?;
    for msg in msgs {
        sink.send(msg);
    }
    sink.flush_blocking(std::time::Duration::from_secs(30))
        .map_err(|e| {
            anyhow::anyhow!("the recording could not be handed to the gRPC server: {e}")
        })?;
    let web = rerun::web_viewer::WebViewerConfig {
        bind_ip: bind.to_string(),
        web_port: re_web_viewer_server::WebViewerServerPort(port),
        connect_to: Vec::new(),
        open_browser: false,
        ..Default::default()
    }
    .host_web_viewer()
    .map_err(|e| anyhow::anyhow!("the web viewer could not be served on {bind}:{port}: {e}"))?;
    let host = if ip.is_ipv6() {
        format!("[{bind}]")
    } else {
        bind.to_string()
    };
    let url = viewer_url(&format!("{host}:{port}"), &format!("{host}:{grpc_port}"));
    if !quiet {
        eprintln!("serving the recording; Ctrl-C stops");
    }
    println!("{url}");
    use std::io::Write;
    std::io::stdout().flush().ok();
    let _keep = (sink, web);
    loop {
        std::thread::park();
    }
}
