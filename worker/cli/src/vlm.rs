//! `pddl-art vlm ask`: one question (with images) to a vision-language model through the
//! pddl-art proxy or any OpenAI-compatible server, printing the reply, usage and latency.

use std::path::{Path, PathBuf};

use ::vlm::{ChatRequest, ChatResponse, ImageType, Message, Part, Role, VlmClient, VlmError};
use vlm_http::{DEFAULT_BASE_URL, HttpClient, HttpConfig, PROXY_TOKEN_ENV};

use crate::exit::{self, VLM_ERROR};
use crate::output::{errln, outln};

/// The exit codes of `pddl-art vlm`, shown by `--help`.
pub const AFTER_HELP: &str = "\
Exit codes:
   0  the model replied
   1  internal error (a bug in pddl-art: please report it)
  21  an image file could not be read, or is not a PNG or JPEG
  23  bad command line
  40  the model could not be asked or did not answer (the error is printed)";

const LONG_ABOUT: &str = "\
Ask a vision-language model one question, with images, and print its reply, then a line with \
the token usage and latency. By default the request goes to the pddl-art proxy on \
http://127.0.0.1:8080/v1, which holds the provider keys (start it with `pddl-art-proxy`); \
the proxy's bearer token, if it needs one, is read from PDDL_ART_PROXY_TOKEN. With --base-url \
it goes directly to any OpenAI-compatible server.

Examples:
  pddl-art vlm ask --model openai/gpt-4o --image frame0.png 'Which objects are on the table?'
  pddl-art vlm ask --model llava --base-url http://127.0.0.1:11434/v1 'Say hello.'";

/// `pddl-art vlm`: talk to vision-language models.
#[derive(clap::Args)]
#[command(long_about = LONG_ABOUT, after_help = AFTER_HELP)]
pub struct VlmArgs {
    #[command(subcommand)]
    command: VlmCommand,
}

#[derive(clap::Subcommand)]
enum VlmCommand {
    /// Ask a model one question, with images, and print its reply, usage and latency.
    #[command(long_about = LONG_ABOUT, after_help = AFTER_HELP)]
    Ask(AskArgs),
}

#[derive(clap::Args)]
struct AskArgs {
    /// The model: through the proxy `openai/<name>`, `anthropic/<name>`, `gemini/<name>`
    /// or a configured local name; with --base-url, the server's own name.
    #[arg(long, value_name = "M")]
    model: String,
    /// An image to show the model (PNG or JPEG); repeat for several, sent in order.
    #[arg(long = "image", value_name = "PNG")]
    images: Vec<PathBuf>,
    /// The API root (default: the pddl-art proxy; Ollama: http://127.0.0.1:11434/v1).
    #[arg(long, value_name = "URL")]
    base_url: Option<String>,
    /// System instructions.
    #[arg(long, value_name = "TEXT")]
    system: Option<String>,
    /// The environment variable holding the bearer token (the proxy's, or a server's key).
    #[arg(long, value_name = "VAR", default_value = PROXY_TOKEN_ENV)]
    token_env: String,
    /// Give up after this many seconds (between chunks, with --stream).
    #[arg(long, value_name = "S", default_value_t = 120.0)]
    timeout: f64,
    /// Ask for a streamed reply (printed once complete).
    #[arg(long)]
    stream: bool,
    /// The most tokens the reply may have.
    #[arg(long, value_name = "N")]
    max_tokens: Option<u32>,
    /// Sampling temperature.
    #[arg(long, value_name = "T")]
    temperature: Option<f64>,
    /// Print the whole response as JSON instead.
    #[arg(long)]
    json: bool,
    /// The question (several words are joined with spaces).
    #[arg(value_name = "TEXT", required = true, num_args = 1..)]
    text: Vec<String>,
}

/// Runs `pddl-art vlm ...` and returns the exit code.
pub fn run(args: VlmArgs) -> u8 {
    match args.command {
        VlmCommand::Ask(ask) => run_ask(&ask),
    }
}

fn run_ask(args: &AskArgs) -> u8 {
    let request = match build_request(args) {
        Ok(request) => request,
        Err((code, message)) => {
            errln!("error: {message}");
            return code;
        }
    };
    let token = std::env::var(&args.token_env).ok().filter(|t| !t.trim().is_empty());
    let config = HttpConfig {
        base_url: args.base_url.clone().unwrap_or_else(|| DEFAULT_BASE_URL.to_owned()),
        api_key_or_token: token,
        timeout_secs: args.timeout,
        stream: args.stream,
        provider: None,
    };
    let client = match HttpClient::new(config) {
        Ok(client) => client,
        Err(e) => {
            errln!("error: {}", error_text(&e));
            return exit::USAGE;
        }
    };
    let runtime = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
        Ok(runtime) => runtime,
        Err(e) => {
            errln!("error: cannot start the async runtime: {e}");
            return exit::INTERNAL;
        }
    };
    match runtime.block_on(client.chat(&request)) {
        Ok(response) => {
            print_response(&response, args.json);
            exit::OK
        }
        Err(e) => {
            match e {
                VlmError::Transport(_) => errln!("error: {}", error_text(&e)),
                _ => errln!("error: {} (from {})", error_text(&e), client.endpoint()),
            }
            if let Some(hint) = hint(&e, args) {
                errln!("hint: {hint}");
            }
            VLM_ERROR
        }
    }
}

/// The request: the question after the images, read from their files.
fn build_request(args: &AskArgs) -> Result<ChatRequest, (u8, String)> {
    let text = args.text.join(" ");
    if text.trim().is_empty() {
        return Err((exit::USAGE, "the question is empty".to_owned()));
    }
    if args.model.trim().is_empty() {
        return Err((exit::USAGE, "--model is empty".to_owned()));
    }
    let mut parts = Vec::with_capacity(args.images.len() + 1);
    for path in &args.images {
        parts.push(read_image(path).map_err(|message| (exit::INPUT_IO, message))?);
    }
    parts.push(Part::text(text));
    let mut request =
        ChatRequest::new(args.model.trim()).with_message(Message::new(Role::User, parts));
    request.system = args.system.clone().filter(|s| !s.trim().is_empty());
    request.sampling.max_tokens = args.max_tokens;
    request.sampling.temperature = args.temperature;
    Ok(request)
}

/// An image part from a PNG or JPEG file (the type is read from the bytes).
fn read_image(path: &Path) -> Result<Part, String> {
    let data =
        std::fs::read(path).map_err(|e| format!("cannot read image {}: {e}", path.display()))?;
    match ImageType::sniff(&data) {
        Some(media_type) => Ok(Part::image(media_type, data)),
        None => Err(format!("{} is not a PNG or JPEG image", path.display())),
    }
}

fn print_response(response: &ChatResponse, json: bool) {
    if json {
        match serde_json::to_string_pretty(response) {
            Ok(text) => outln!("{text}"),
            Err(e) => errln!("error: cannot print the response as JSON: {e}"),
        }
        return;
    }
    let text = response.message.text();
    if !text.is_empty() {
        outln!("{text}");
    }
    for (id, name, arguments) in response.message.tool_calls() {
        outln!("tool call {id}: {name}({arguments})");
    }
    outln!(
        "[{} input + {} output tokens; latency {:.0} ms; {} {}; stop: {}]",
        response.usage.input_tokens,
        response.usage.output_tokens,
        response.latency_ms,
        response.provider,
        response.model,
        stop_text(&response.stop_reason),
    );
}

fn stop_text(stop: &::vlm::StopReason) -> String {
    use ::vlm::StopReason::*;
    match stop {
        EndTurn => "end of turn".into(),
        ToolUse => "tool use".into(),
        MaxTokens => "token limit (raise --max-tokens)".into(),
        StopSequence => "stop sequence".into(),
        ContentFilter => "content filter".into(),
        Other(reason) => reason.clone(),
    }
}

fn error_text(error: &VlmError) -> String {
    match error {
        VlmError::Timeout => "the model did not reply in time (see --timeout)".to_owned(),
        other => other.to_string(),
    }
}

/// What to try next, for the errors that have an obvious fix.
fn hint(error: &VlmError, args: &AskArgs) -> Option<String> {
    match error {
        VlmError::Transport(_) => Some(match &args.base_url {
            None => "is the proxy running? Start it with `pddl-art-proxy`, or pass --base-url \
                     (Ollama: http://127.0.0.1:11434/v1)"
                .to_owned(),
            Some(url) => format!("is a server running at {url}?"),
        }),
        VlmError::Http { status: 401 | 403, .. } => {
            Some(format!("set the bearer token in the environment variable {}", args.token_env))
        }
        VlmError::Http { status: 404, .. } => {
            Some("check --model and that --base-url ends with /v1".to_owned())
        }
        VlmError::RateLimited { retry_after_secs: Some(secs) } => {
            Some(format!("try again in {secs} s"))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use std::io::{Read, Write};
    use std::net::TcpListener;

    use super::*;

    fn args(base_url: Option<String>, images: Vec<PathBuf>) -> AskArgs {
        AskArgs {
            model: "fake".into(),
            images,
            base_url,
            system: Some("Be brief.".into()),
            token_env: "PDDL_ART_TEST_TOKEN_UNSET".into(),
            timeout: 5.0,
            stream: false,
            max_tokens: Some(64),
            temperature: None,
            json: false,
            text: vec!["What".into(), "is this?".into()],
        }
    }

    /// A one-shot HTTP server on loopback answering `status` and `body`; returns its base
    /// URL and a handle yielding the request it received.
    fn serve_once(status: u16, body: &'static str) -> (String, std::thread::JoinHandle<String>) {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let base_url = format!("http://{}/v1", listener.local_addr().unwrap());
        let handle = std::thread::spawn(move || {
            let (mut socket, _) = listener.accept().unwrap();
            let mut data = Vec::new();
            let mut buf = [0u8; 65536];
            loop {
                let n = socket.read(&mut buf).unwrap();
                data.extend_from_slice(&buf[..n]);
                let text = String::from_utf8_lossy(&data).into_owned();
                if let Some(at) = text.find("\r\n\r\n") {
                    let length: usize = text
                        .lines()
                        .find_map(|l| {
                            l.to_ascii_lowercase()
                                .strip_prefix("content-length:")
                                .map(|v| v.trim().to_owned())
                        })
                        .and_then(|v| v.parse().ok())
                        .unwrap_or(0);
                    if data.len() >= at + 4 + length || n == 0 {
                        break;
                    }
                }
            }
            let reply = format!(
                "HTTP/1.1 {status} X\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
                body.len()
            );
            socket.write_all(reply.as_bytes()).unwrap();
            String::from_utf8_lossy(&data).into_owned()
        });
        (base_url, handle)
    }

    #[test]
    fn a_question_with_an_image_is_asked_and_answered() {
        let dir = std::env::temp_dir().join(format!("pddl-art-vlm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("frame.png");
        std::fs::write(&png, b"\x89PNG\r\n\x1a\n0123").unwrap();
        let (base_url, server) = serve_once(
            200,
            r#"{"model":"fake","choices":[{"message":{"content":"A cube."},"finish_reason":"stop"}],"usage":{"prompt_tokens":5,"completion_tokens":2}}"#,
        );
        assert_eq!(run_ask(&args(Some(base_url), vec![png])), exit::OK);
        let received = server.join().unwrap();
        assert!(received.starts_with("POST /v1/chat/completions "), "{received}");
        assert!(received.contains("data:image/png;base64,iVBORw0KGgowMTIz"), "{received}");
        assert!(received.contains("\"What is this?\""), "{received}");
        assert!(received.contains("\"max_tokens\":64"), "{received}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_error_reply_exits_40() {
        let (base_url, server) = serve_once(500, r#"{"error":{"message":"upstream failed"}}"#);
        assert_eq!(run_ask(&args(Some(base_url), vec![])), VLM_ERROR);
        server.join().unwrap();
    }

    #[test]
    fn unreadable_or_non_image_files_exit_21() {
        let missing = PathBuf::from("/nonexistent/frame.png");
        assert_eq!(run_ask(&args(None, vec![missing])), exit::INPUT_IO);
        let dir = std::env::temp_dir().join(format!("pddl-art-vlm-txt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text = dir.join("notes.png");
        std::fs::write(&text, b"not an image").unwrap();
        assert_eq!(run_ask(&args(None, vec![text])), exit::INPUT_IO);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_options_exit_23() {
        let mut bad_url = args(Some("localhost:8080".into()), vec![]);
        assert_eq!(run_ask(&bad_url), exit::USAGE);
        bad_url.base_url = None;
        bad_url.timeout = -1.0;
        assert_eq!(run_ask(&bad_url), exit::USAGE);
        let mut empty = args(None, vec![]);
        empty.text = vec![" ".into()];
        assert_eq!(run_ask(&empty), exit::USAGE);
    }

    #[test]
    fn a_server_that_is_not_there_exits_40() {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let base_url = format!("http://{}/v1", listener.local_addr().unwrap());
        drop(listener);
        assert_eq!(run_ask(&args(Some(base_url), vec![])), VLM_ERROR);
    }
}
