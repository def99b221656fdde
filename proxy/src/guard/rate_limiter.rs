//! `RateLimiter`: a token bucket per client address.

use std::collections::HashMap;
use std::net::IpAddr;
use std::sync::Mutex;
use std::time::Instant;

/// Buckets kept before full (idle) ones are dropped.
const PRUNE_ABOVE: usize = 4096;

#[derive(Clone, Copy, Debug)]
struct Bucket {
    tokens: f64,
    last: Instant,
}

/// Per-client token buckets: `burst` requests at once, refilled at `per_sec` a second.
///
/// Clients are told apart by IP address (behind a reverse proxy all clients share one; the
/// proxy is meant to be reached directly). Memory is bounded: once more than a few thousand
/// clients are known, buckets that have refilled completely are dropped (a new bucket is
/// full, so nothing changes for them).
#[derive(Debug)]
pub struct RateLimiter {
    burst: f64,
    per_sec: f64,
    buckets: Mutex<HashMap<IpAddr, Bucket>>,
}

impl RateLimiter {
    /// A limiter with these bucket parameters.
    pub fn new(burst: u32, per_sec: f64) -> Self {
        Self {
            burst: f64::from(burst.max(1)),
            per_sec: per_sec.max(1e-6),
            buckets: Mutex::new(HashMap::new()),
        }
    }

    /// Takes a token for `client` at `now`; `Err(seconds)` to wait when the bucket is empty.
    pub fn check(&self, client: IpAddr, now: Instant) -> Result<(), u64> {
        let mut buckets = self.buckets.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        if buckets.len() > PRUNE_ABOVE {
            let (burst, per_sec) = (self.burst, self.per_sec);
            buckets.retain(|_, b| {
                b.tokens + now.saturating_duration_since(b.last).as_secs_f64() * per_sec < burst
            });
        }
        let bucket = buckets.entry(client).or_insert(Bucket { tokens: self.burst, last: now });
        let elapsed = now.saturating_duration_since(bucket.last).as_secs_f64();
        bucket.tokens = (bucket.tokens + elapsed * self.per_sec).min(self.burst);
        bucket.last = now;
        if bucket.tokens >= 1.0 {
            bucket.tokens -= 1.0;
            Ok(())
        } else {
            Err(((1.0 - bucket.tokens) / self.per_sec).ceil().max(1.0) as u64)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn bursts_then_refills() {
        let limiter = RateLimiter::new(2, 1.0);
        let a: IpAddr = [10, 0, 0, 1].into();
        let b: IpAddr = [10, 0, 0, 2].into();
        let t0 = Instant::now();
        assert_eq!(limiter.check(a, t0), Ok(()));
        assert_eq!(limiter.check(a, t0), Ok(()));
        assert_eq!(limiter.check(a, t0), Err(1));
        assert_eq!(limiter.check(b, t0), Ok(()));
        assert_eq!(limiter.check(a, t0 + Duration::from_millis(1100)), Ok(()));
        assert_eq!(limiter.check(a, t0 + Duration::from_millis(1100)), Err(1));
    }

    #[test]
    fn an_hourly_bucket_says_how_long_to_wait() {
        // The share bucket's defaults: 10 at once, 30 an hour (one every 120 s).
        let limiter = RateLimiter::new(10, 30.0 / 3600.0);
        let a: IpAddr = [10, 0, 0, 1].into();
        let t0 = Instant::now();
        for _ in 0..10 {
            assert_eq!(limiter.check(a, t0), Ok(()));
        }
        assert_eq!(limiter.check(a, t0), Err(120));
        assert_eq!(limiter.check(a, t0 + Duration::from_millis(60_500)), Err(60));
        assert_eq!(limiter.check(a, t0 + Duration::from_secs(121)), Ok(()));
        // The second past the token's 120 s is kept.
        assert_eq!(limiter.check(a, t0 + Duration::from_secs(121)), Err(119));
        // A clock that goes backwards refills nothing.
        assert_eq!(limiter.check(a, t0), Err(119));
    }

    #[test]
    fn memory_stays_bounded() {
        let limiter = RateLimiter::new(1, 1000.0);
        let t0 = Instant::now();
        for i in 0..20_000u32 {
            let _ = limiter
                .check(IpAddr::from(i.to_be_bytes()), t0 + Duration::from_millis(u64::from(i)));
        }
        assert!(limiter.buckets.lock().unwrap().len() <= PRUNE_ABOVE + 1);
    }
}
