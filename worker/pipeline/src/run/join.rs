//! Running a few futures at once without an executor or a dependency: [`all`] polls every
//! unfinished future whenever any of them is woken, and returns the outputs in the order the
//! futures were given (so records and replays do not depend on which answer came first).

use std::future::poll_fn;
use std::task::Poll;

use vlm::BoxFuture;

/// The outputs of `futures`, in their order, once all are done.
pub async fn all<T>(futures: Vec<BoxFuture<'_, T>>) -> Vec<T> {
    let mut pending: Vec<Option<BoxFuture<'_, T>>> = futures.into_iter().map(Some).collect();
    let mut outputs: Vec<Option<T>> = pending.iter().map(|_| None).collect();
    poll_fn(|cx| {
        let mut waiting = false;
        for (slot, output) in pending.iter_mut().zip(outputs.iter_mut()) {
            if let Some(future) = slot {
                match future.as_mut().poll(cx) {
                    Poll::Ready(v) => {
                        *output = Some(v);
                        *slot = None;
                    }
                    Poll::Pending => waiting = true,
                }
            }
        }
        if waiting { Poll::Pending } else { Poll::Ready(()) }
    })
    .await;
    outputs.into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    use std::future::Future;
    use std::pin::Pin;
    use std::task::{Context, Waker};

    use super::*;

    /// Ready after `n` polls (waking itself each time).
    struct After(usize, u32);

    impl Future for After {
        type Output = u32;
        fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<u32> {
            if self.0 == 0 {
                Poll::Ready(self.1)
            } else {
                self.0 -= 1;
                cx.waker().wake_by_ref();
                Poll::Pending
            }
        }
    }

    #[test]
    fn outputs_keep_the_given_order_whatever_finishes_first() {
        let futures: Vec<BoxFuture<'_, u32>> =
            vec![Box::pin(After(3, 1)), Box::pin(After(0, 2)), Box::pin(After(1, 3))];
        let mut joined = std::pin::pin!(all(futures));
        let mut cx = Context::from_waker(Waker::noop());
        let mut polls = 0;
        let out = loop {
            polls += 1;
            if let Poll::Ready(v) = joined.as_mut().poll(&mut cx) {
                break v;
            }
        };
        assert_eq!(out, vec![1, 2, 3]);
        assert_eq!(polls, 4, "all three advance together: the slowest decides");
        assert_eq!(crate::run::ready::now(all::<u32>(Vec::new())), Some(Vec::new()));
    }
}
