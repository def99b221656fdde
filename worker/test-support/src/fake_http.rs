//! A scripted HTTP/1.1 server on 127.0.0.1: it answers each request with the next reply of
//! its script and logs what it received. The client tests of `vlm-http` and of the CLI talk
//! to it; nothing leaves loopback.

use std::collections::VecDeque;
use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use serde_json::Value;

/// A request as the server received it.
#[derive(Clone, Debug)]
pub struct Received {
    /// `POST /v1/chat/completions HTTP/1.1`.
    pub request_line: String,
    /// The headers, names as sent.
    pub headers: Vec<(String, String)>,
    /// The body as JSON (`null` when it is not JSON).
    pub body: Value,
}

impl Received {
    /// The value of the header `name` (any case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(n, _)| n.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
}

/// What the server answers to one request.
#[derive(Clone, Debug)]
pub enum Reply {
    /// A complete response with a `Content-Length`.
    Full {
        status: u16,
        content_type: &'static str,
        headers: Vec<(&'static str, String)>,
        body: Vec<u8>,
    },
    /// An SSE body written in pieces (with a pause after each), then the connection closes.
    Sse { pieces: Vec<String>, pause_ms: u64 },
    /// A chunked body whose connection closes in the middle of a chunk.
    ChunkedCut { first: String },
    /// Waits, then answers.
    Slow { delay_ms: u64, then: Box<Reply> },
}

impl Reply {
    /// A JSON response.
    pub fn json(status: u16, body: &Value) -> Reply {
        Reply::full(status, "application/json", body.to_string())
    }

    /// A complete response of any type.
    pub fn full(status: u16, content_type: &'static str, body: impl Into<Vec<u8>>) -> Reply {
        Reply::Full { status, content_type, headers: Vec::new(), body: body.into() }
    }

    /// The same response with one more header (on a [`Reply::Full`] only).
    #[must_use]
    pub fn with_header(mut self, name: &'static str, value: impl Into<String>) -> Reply {
        if let Reply::Full { headers, .. } = &mut self {
            headers.push((name, value.into()));
        }
        self
    }
}

/// What the server received, in arrival order.
pub type Log = Arc<Mutex<Vec<Received>>>;

/// How long the server waits for a request's bytes before it gives the connection up.
const READ_TIMEOUT: Duration = Duration::from_secs(10);

/// Starts the server with its replies (one per request, in order; a request beyond them
/// gets a 500); returns its `/v1` base URL and the log of received requests. Each
/// connection is served on its own thread, so a slow reply does not hold the next request.
///
/// # Panics
/// If no loopback port can be bound.
pub fn serve(replies: Vec<Reply>) -> (String, Log) {
    #[allow(clippy::expect_used)] // A test cannot run without its server.
    let listener = TcpListener::bind("127.0.0.1:0").expect("a loopback port for the fake server");
    let base_url = match listener.local_addr() {
        Ok(addr) => format!("http://{addr}/v1"),
        Err(e) => panic!("the fake server has no address: {e}"),
    };
    let log: Log = Arc::default();
    let replies = Arc::new(Mutex::new(VecDeque::from(replies)));
    let server_log = log.clone();
    std::thread::spawn(move || {
        for socket in listener.incoming() {
            let Ok(socket) = socket else { continue };
            let (log, replies) = (server_log.clone(), replies.clone());
            std::thread::spawn(move || answer(socket, &log, &replies));
        }
    });
    (base_url, log)
}

fn answer(mut socket: TcpStream, log: &Log, replies: &Mutex<VecDeque<Reply>>) {
    let _ = socket.set_read_timeout(Some(READ_TIMEOUT));
    let Some(received) = read_request(&mut socket) else { return };
    log.lock().unwrap_or_else(PoisonError::into_inner).push(received);
    let reply = replies.lock().unwrap_or_else(PoisonError::into_inner).pop_front();
    let reply = reply.unwrap_or_else(|| {
        Reply::full(
            500,
            "application/json",
            &b"{\"error\":{\"message\":\"the fake server has no reply left\"}}"[..],
        )
    });
    write_reply(&mut socket, reply);
    let _ = socket.shutdown(std::net::Shutdown::Both);
}

/// Reads one request with a `Content-Length` body; `None` if the client went away first.
fn read_request(socket: &mut TcpStream) -> Option<Received> {
    let mut data = Vec::new();
    let mut buf = [0u8; 65536];
    let head_end = loop {
        if let Some(at) = data.windows(4).position(|w| w == b"\r\n\r\n") {
            break at;
        }
        let n = socket.read(&mut buf).ok().filter(|n| *n > 0)?;
        data.extend_from_slice(&buf[..n]);
    };
    let head = String::from_utf8(data[..head_end].to_vec()).ok()?;
    let mut lines = head.split("\r\n");
    let request_line = lines.next()?.to_owned();
    let headers: Vec<(String, String)> = lines
        .filter_map(|line| line.split_once(':'))
        .map(|(n, v)| (n.trim().to_owned(), v.trim().to_owned()))
        .collect();
    let length: usize = headers
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case("content-length"))
        .and_then(|(_, v)| v.parse().ok())
        .unwrap_or(0);
    let mut body = data[head_end + 4..].to_vec();
    while body.len() < length {
        let n = socket.read(&mut buf).ok().filter(|n| *n > 0)?;
        body.extend_from_slice(&buf[..n]);
    }
    let body = serde_json::from_slice(&body).unwrap_or(Value::Null);
    Some(Received { request_line, headers, body })
}

fn write_reply(socket: &mut TcpStream, reply: Reply) {
    match reply {
        Reply::Full { status, content_type, headers, body } => {
            let mut head = format!(
                "HTTP/1.1 {status} Fake\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\nConnection: close\r\n",
                body.len()
            );
            for (name, value) in headers {
                head.push_str(&format!("{name}: {value}\r\n"));
            }
            head.push_str("\r\n");
            let _ = socket.write_all(head.as_bytes());
            let _ = socket.write_all(&body);
        }
        Reply::Sse { pieces, pause_ms } => {
            let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n";
            let _ = socket.write_all(head.as_bytes());
            for piece in pieces {
                let _ = socket.write_all(piece.as_bytes());
                let _ = socket.flush();
                std::thread::sleep(Duration::from_millis(pause_ms));
            }
        }
        Reply::ChunkedCut { first } => {
            let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nTransfer-Encoding: chunked\r\n\r\n";
            let chunk = format!("{:x}\r\n{first}\r\n", first.len());
            let _ = socket.write_all(head.as_bytes());
            let _ = socket.write_all(chunk.as_bytes());
            // A chunk announced as 0x100 bytes, of which only a few arrive.
            let _ = socket.write_all(b"100\r\ndata: {\"cho");
            let _ = socket.flush();
            std::thread::sleep(Duration::from_millis(50));
        }
        Reply::Slow { delay_ms, then } => {
            std::thread::sleep(Duration::from_millis(delay_ms));
            write_reply(socket, *then);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn post(base_url: &str, body: &str) -> String {
        let addr = base_url.trim_start_matches("http://").trim_end_matches("/v1");
        let mut socket = TcpStream::connect(addr).unwrap();
        let request = format!(
            "POST /v1/chat/completions HTTP/1.1\r\nHost: x\r\nX-Token: t\r\nContent-Length: {}\r\n\r\n{body}",
            body.len()
        );
        socket.write_all(request.as_bytes()).unwrap();
        let mut reply = String::new();
        socket.read_to_string(&mut reply).unwrap();
        reply
    }

    #[test]
    fn replies_in_order_and_logs_what_it_got() {
        let (base_url, log) = serve(vec![
            Reply::json(200, &serde_json::json!({"a": 1})).with_header("Retry-After", "7"),
        ]);
        let first = post(&base_url, "{\"q\": 1}");
        assert!(first.starts_with("HTTP/1.1 200 Fake\r\n"), "{first}");
        assert!(first.contains("Retry-After: 7\r\n") && first.ends_with("{\"a\":1}"), "{first}");
        let second = post(&base_url, "not json");
        assert!(second.starts_with("HTTP/1.1 500 Fake\r\n") && second.contains("no reply left"));
        let log = log.lock().unwrap();
        assert_eq!(log[0].request_line, "POST /v1/chat/completions HTTP/1.1");
        assert_eq!(log[0].header("x-token"), Some("t"));
        assert_eq!(log[0].body, serde_json::json!({"q": 1}));
        assert_eq!(log[1].body, Value::Null);
    }
}
