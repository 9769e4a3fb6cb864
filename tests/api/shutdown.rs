//! Graceful shutdown: the server future completes after the signal, and a request in flight
//! at that moment still gets its answer.

use std::time::{Duration, Instant};

use serde_json::json;

use crate::helpers::spawn_app;

#[tokio::test]
async fn in_flight_requests_finish_after_the_shutdown_signal() {
    let mut app = spawn_app().await;
    // Long enough to be caught in flight: about a second in a debug build.
    let per_side = if cfg!(debug_assertions) { 250 } else { 4000 };
    let client = app.client.clone();
    let url = app.url("/solve");
    let request = tokio::spawn(async move {
        client.post(url).json(&json!({ "task": { "points_per_side": per_side } })).send().await.unwrap()
    });
    let deadline = Instant::now() + Duration::from_secs(20);
    while app.active_solves().await == 0 {
        assert!(Instant::now() < deadline, "the solve never started");
        tokio::time::sleep(Duration::from_millis(1)).await;
    }
    let addr = app.addr;
    app.begin_shutdown();
    let server = app.server();

    let res = request.await.unwrap();
    assert_eq!(res.status(), 200);
    let body: serde_json::Value = res.json().await.unwrap();
    assert_eq!(body["points"], 4 * per_side + 20);

    let finished = tokio::time::timeout(Duration::from_secs(10), server).await;
    finished.expect("the server stopped").unwrap().expect("cleanly");
    // And it no longer accepts connections.
    assert!(tokio::net::TcpStream::connect(addr).await.is_err());
}

#[tokio::test]
async fn an_idle_server_stops_at_once() {
    let app = spawn_app().await;
    assert_eq!(app.get("/healthz").await.status, 200);
    tokio::time::timeout(Duration::from_secs(5), app.shutdown()).await.expect("stopped").unwrap();
}
