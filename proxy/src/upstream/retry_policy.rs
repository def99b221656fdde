//! `RetryPolicy`: which upstream failures are retried, and how long to wait before each retry.

use std::time::{Duration, SystemTime};

use axum::http::{HeaderMap, StatusCode};

/// When and how the proxy retries an upstream call.
///
/// A retry happens only when the upstream did not start answering: the connection could not
/// be made, or it replied with a status that says no completion was produced (429, 500, 502,
/// 503, 529), before any of its body was read. A timeout after the request was sent, a 504,
/// or a stream that broke after it began are never retried, since the provider may already
/// be generating (and billing) that completion. Every response says how many retries it took
/// in the `x-pddl-art-upstream-retries` header.
#[derive(Clone, Debug, PartialEq)]
pub struct RetryPolicy {
    /// Retries after the first attempt (0 disables retrying).
    pub max_retries: u32,
    /// The delay before the first retry, doubled for each further one.
    pub base_delay: Duration,
    /// The largest backoff delay.
    pub max_delay: Duration,
    /// The longest upstream `Retry-After` the proxy waits out; a longer one is passed on to
    /// the client instead.
    pub max_retry_after: Duration,
}

impl Default for RetryPolicy {
    fn default() -> Self {
        Self {
            max_retries: 2,
            base_delay: Duration::from_millis(500),
            max_delay: Duration::from_secs(8),
            max_retry_after: Duration::from_secs(30),
        }
    }
}

impl RetryPolicy {
    /// Whether an upstream status means "nothing was produced, try again".
    pub fn is_retryable_status(status: StatusCode) -> bool {
        matches!(status.as_u16(), 429 | 500 | 502 | 503 | 529)
    }

    /// The backoff before retry number `retry_idx` (0 for the first retry): exponential with
    /// "equal jitter" (between half and all of the exponential delay). `unit` is a random
    /// number in `[0, 1)`.
    pub fn backoff(&self, retry_idx: u32, unit: f64) -> Duration {
        let factor = 2u32.saturating_pow(retry_idx.min(20));
        let exp = self.base_delay.saturating_mul(factor).min(self.max_delay);
        exp.mul_f64(0.5 + 0.5 * unit.clamp(0.0, 1.0))
    }

    /// The delay before the next retry given the upstream's reply headers: its `retry-after-ms`
    /// or `Retry-After` (seconds or an HTTP date) when present, the backoff otherwise.
    /// `None` when the upstream asks for a longer wait than [`Self::max_retry_after`].
    pub fn delay_for(&self, headers: &HeaderMap, retry_idx: u32, unit: f64) -> Option<Duration> {
        match retry_after(headers, SystemTime::now()) {
            Some(wait) if wait > self.max_retry_after => None,
            Some(wait) => Some(wait),
            None => Some(self.backoff(retry_idx, unit)),
        }
    }
}

/// The wait an upstream asks for, from `retry-after-ms` (OpenAI, Anthropic) or `Retry-After`
/// (whole seconds or an HTTP date, RFC 9110), relative to `now`.
pub fn retry_after(headers: &HeaderMap, now: SystemTime) -> Option<Duration> {
    let text = |name: &str| headers.get(name).and_then(|v| v.to_str().ok()).map(str::trim);
    if let Some(ms) = text("retry-after-ms").and_then(|t| t.parse::<f64>().ok())
        && ms.is_finite()
        && ms >= 0.0
    {
        return Some(Duration::from_secs_f64(ms.min(86_400_000.0) / 1000.0));
    }
    let value = text("retry-after")?;
    if let Ok(secs) = value.parse::<u64>() {
        return Some(Duration::from_secs(secs.min(86_400)));
    }
    let date = httpdate::parse_http_date(value).ok()?;
    Some(date.duration_since(now).unwrap_or(Duration::ZERO))
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    fn headers(pairs: &[(&'static str, &'static str)]) -> HeaderMap {
        let mut map = HeaderMap::new();
        for (name, value) in pairs {
            map.insert(*name, HeaderValue::from_static(value));
        }
        map
    }

    #[test]
    fn retryable_statuses() {
        for code in [429, 500, 502, 503, 529] {
            assert!(RetryPolicy::is_retryable_status(StatusCode::from_u16(code).unwrap()));
        }
        for code in [200, 400, 401, 404, 413, 504] {
            assert!(!RetryPolicy::is_retryable_status(StatusCode::from_u16(code).unwrap()));
        }
    }

    #[test]
    fn backoff_doubles_with_jitter_and_caps() {
        let policy = RetryPolicy::default();
        assert_eq!(policy.backoff(0, 0.0), Duration::from_millis(250));
        assert_eq!(policy.backoff(0, 1.0), Duration::from_millis(500));
        assert_eq!(policy.backoff(1, 1.0), Duration::from_millis(1000));
        assert_eq!(policy.backoff(30, 1.0), Duration::from_secs(8));
    }

    #[test]
    fn retry_after_forms() {
        let now = SystemTime::UNIX_EPOCH + Duration::from_secs(1_000_000_000);
        assert_eq!(
            retry_after(&headers(&[("retry-after", "3")]), now),
            Some(Duration::from_secs(3))
        );
        assert_eq!(
            retry_after(&headers(&[("retry-after-ms", "250"), ("retry-after", "3")]), now),
            Some(Duration::from_millis(250))
        );
        // 2001-09-09T01:46:40Z is `now`; ten seconds later:
        let date = headers(&[("retry-after", "Sun, 09 Sep 2001 01:46:50 GMT")]);
        assert_eq!(retry_after(&date, now), Some(Duration::from_secs(10)));
        assert_eq!(retry_after(&headers(&[("retry-after", "soon")]), now), None);
        assert_eq!(retry_after(&HeaderMap::new(), now), None);
    }

    #[test]
    fn long_retry_after_is_not_waited_out() {
        let policy = RetryPolicy::default();
        assert_eq!(policy.delay_for(&headers(&[("retry-after", "600")]), 0, 0.5), None);
        assert_eq!(
            policy.delay_for(&headers(&[("retry-after", "2")]), 0, 0.5),
            Some(Duration::from_secs(2))
        );
    }
}
