//! The server: the router with its cross-cutting layers, run on a listener until a shutdown
//! future completes. Taking the listener and the shutdown future as arguments is what lets
//! the tests bind 127.0.0.1:0 and stop the server when they like.

use std::future::Future;
use std::time::Duration;

use axum::Router;
use axum::extract::Request;
use axum::http::{HeaderName, HeaderValue, Method, header};
use axum::middleware::{self, Next};
use axum::response::Response;
use tokio::net::TcpListener;
use tokio::sync::watch;
use tower_http::compression::CompressionLayer;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::{DefaultOnResponse, TraceLayer};
use tracing::Level;

use crate::api::{self, AppState};
use crate::config::Config;

const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

/// The complete application: routes plus, from the outside in, tracing, request ids, CORS
/// (only when origins are configured) and gzip compression (when the client asks for it).
pub fn app(state: AppState) -> Router {
    let cors = (!state.config.cors_origins.is_empty()).then(|| cors_layer(&state.config.cors_origins));
    let mut router = api::router(state).layer(CompressionLayer::new());
    if let Some(cors) = cors {
        router = router.layer(cors);
    }
    router
        .layer(middleware::from_fn(record_request_id))
        .layer(PropagateRequestIdLayer::new(REQUEST_ID))
        .layer(SetRequestIdLayer::new(REQUEST_ID, MakeRequestUuid))
        // Outermost, so it times and logs every response, the layers' own included.
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(|req: &Request| {
                    tracing::info_span!(
                        "request",
                        method = %req.method(),
                        path = %req.uri().path(),
                        request_id = tracing::field::Empty,
                    )
                })
                .on_response(DefaultOnResponse::new().level(Level::INFO).latency_unit(tower_http::LatencyUnit::Micros)),
        )
}

/// Puts the request id (a client's `x-request-id`, or a fresh UUID) on the request's span.
/// It runs inside the trace span but after the id is set, hence a separate step.
async fn record_request_id(req: Request, next: Next) -> Response {
    if let Some(id) = req.headers().get(&REQUEST_ID).and_then(|v| v.to_str().ok()) {
        tracing::Span::current().record("request_id", id);
    }
    next.run(req).await
}

fn cors_layer(origins: &[String]) -> CorsLayer {
    let origins: Vec<HeaderValue> = origins
        .iter()
        .filter_map(|o| {
            HeaderValue::from_str(o.trim())
                .inspect_err(|_| tracing::warn!(origin = %o, "ignoring an invalid CORS origin"))
                .ok()
        })
        .collect();
    CorsLayer::new()
        .allow_origin(AllowOrigin::list(origins))
        .allow_methods([Method::GET, Method::POST])
        .allow_headers([header::CONTENT_TYPE, REQUEST_ID])
        .expose_headers([REQUEST_ID, HeaderName::from_static("server-timing")])
        .max_age(Duration::from_secs(3600))
}

/// Serves on `listener` until `shutdown` completes, then stops accepting connections and
/// returns once every in-flight request has been answered (graceful shutdown).
pub async fn run(
    listener: TcpListener,
    config: Config,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let (tx, rx) = watch::channel(false);
    let tx = std::sync::Arc::new(tx);
    let app = app(AppState::new(config, rx));
    if let Ok(addr) = listener.local_addr() {
        tracing::info!(%addr, version = env!("CARGO_PKG_VERSION"), "listening");
    }
    let notify = tx.clone();
    axum::serve(listener, app)
        .with_graceful_shutdown(async move {
            shutdown.await;
            tracing::info!("shutdown requested: finishing in-flight requests");
            // Tell long-lived handlers; they hold receivers of this channel.
            let _ = notify.send(true);
        })
        .await?;
    // Upgraded connections (WebSockets) are not tracked by axum's graceful shutdown: wait for
    // their tasks, which hold the state and so a receiver, to send 1001 and end.
    if tokio::time::timeout(Duration::from_secs(5), tx.closed()).await.is_err() {
        tracing::warn!("WebSocket streams still open after 5 s; stopping anyway");
    }
    Ok(())
}

/// Completes on ctrl-c or SIGTERM (what a container runtime sends to stop a service).
pub async fn shutdown_signal() {
    let ctrl_c = async {
        if tokio::signal::ctrl_c().await.is_err() {
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => {},
        () = terminate => {},
    }
}
