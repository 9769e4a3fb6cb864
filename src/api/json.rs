//! The JSON body extractor. Unlike `axum::Json`, its rejection is the service's own
//! [`ApiError`], so a malformed body gets the same problem shape as every other failure, with
//! the exact path of the offending value (`task.polygon[2][0]`) from `serde_path_to_error`.

use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{StatusCode, header};
use serde::de::{self, Deserialize, DeserializeOwned, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::error::Category;

use super::problem::ApiError;

/// A request body parsed as JSON into `T`.
#[derive(Debug, Clone, Copy, Default)]
pub struct ApiJson<T>(pub T);

/// Whether a Content-Type declares JSON: `application/json` or `application/<x>+json`, any
/// parameters (`; charset=utf-8`).
fn is_json(content_type: &str) -> bool {
    let essence = content_type.split(';').next().unwrap_or("").trim().to_ascii_lowercase();
    essence == "application/json" || (essence.starts_with("application/") && essence.ends_with("+json"))
}

impl<S: Send + Sync, T: DeserializeOwned> FromRequest<S> for ApiJson<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let content_type = req.headers().get(header::CONTENT_TYPE).map(|v| v.to_str().unwrap_or("(not text)"));
        if !content_type.is_some_and(is_json) {
            return Err(ApiError::unsupported_media_type(content_type));
        }
        // The body limit is axum's `DefaultBodyLimit`, set from the configuration in the router.
        let limit = req.extensions().get::<BodyLimit>().map_or(0, |l| l.0);
        let bytes = Bytes::from_request(req, state).await.map_err(|e| {
            if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::payload_too_large(limit)
            } else {
                ApiError::unreadable_body(e.body_text())
            }
        })?;
        parse_json(&bytes).map(ApiJson)
    }
}

/// The configured body limit, as a request extension so the 413 can state it.
#[derive(Clone, Copy, Debug)]
pub struct BodyLimit(pub usize);

/// Parses `bytes` as a `T`, naming the path of the first offending value. Syntax errors
/// (truncated or invalid JSON, trailing characters) are 400; well-formed JSON of the wrong
/// shape is 422.
pub fn parse_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let Object(value) = serde_path_to_error::deserialize(&mut de).map_err(path_error)?;
    de.end().map_err(|e| classify(Vec::new(), e))?;
    Ok(value)
}

/// [`parse_json`] for an envelope: the top-level fields named in `take` are removed first and
/// returned as they are, the rest is parsed as a `T` (with `T`'s own checks, unknown fields
/// included). For the WebSocket, whose message is a SolveRequest plus `pace_ms`.
pub fn parse_json_taking<T: DeserializeOwned>(
    bytes: &[u8],
    take: &[&str],
) -> Result<(T, serde_json::Map<String, serde_json::Value>), ApiError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value: serde_json::Value = serde_path_to_error::deserialize(&mut de).map_err(path_error)?;
    de.end().map_err(|e| classify(Vec::new(), e))?;
    let serde_json::Value::Object(mut map) = value else {
        return Err(ApiError::schema(String::new(), "expected a JSON object".into()));
    };
    let taken = take.iter().filter_map(|k| map.remove_entry(*k)).collect();
    let Object(parsed) = serde_path_to_error::deserialize(serde_json::Value::Object(map)).map_err(path_error)?;
    Ok((parsed, taken))
}

/// Objects only. serde's derived structs also accept a JSON array of their fields in order
/// (`[]` would be an empty request); the wire format has named fields only, so a struct is
/// read through these.
struct Object<T>(T);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Object<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        object(d).map(Object)
    }
}

struct ObjectVisitor<T>(std::marker::PhantomData<T>);

impl<'de, T: Deserialize<'de>> Visitor<'de> for ObjectVisitor<T> {
    type Value = T;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON object")
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        T::deserialize(de::value::MapAccessDeserializer::new(map))
    }
}

/// Reads a struct from a JSON object only (see [`Object`]); for `deserialize_with`.
pub fn object<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<T, D::Error> {
    d.deserialize_map(ObjectVisitor(std::marker::PhantomData))
}

/// [`object`] for an optional field (`null` is `None`).
pub fn opt_object<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    Option::<Object<T>>::deserialize(d).map(|o| o.map(|Object(t)| t))
}

/// An optional array of structs, each from a JSON object only.
pub fn opt_objects<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<Vec<T>>, D::Error> {
    struct Objects<T>(Vec<T>);
    impl<'de, T: Deserialize<'de>> Deserialize<'de> for Objects<T> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V<T>(std::marker::PhantomData<T>);
            impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
                type Value = Vec<T>;
                fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                    f.write_str("an array of JSON objects")
                }
                fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<T>, A::Error> {
                    let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(64));
                    while let Some(Object(t)) = seq.next_element::<Object<T>>()? {
                        out.push(t);
                    }
                    Ok(out)
                }
            }
            d.deserialize_seq(V(std::marker::PhantomData)).map(Objects)
        }
    }
    Option::<Objects<T>>::deserialize(d).map(|o| o.map(|Objects(v)| v))
}

/// The field name in the rest of serde's "unknown field `NAME`, expected …" / "missing field
/// `NAME` at line …" message. A key may itself contain backticks, so the name ends at the closing
/// backtick that serde's own text follows, not at the first one.
fn field_name(rest: &str) -> &str {
    // serde_json appends " at line L column C" to the message.
    ["`, expected", "`, there are no fields", "` at line "]
        .iter()
        .filter_map(|end| rest.find(end))
        .min()
        .map_or_else(|| rest.strip_suffix('`').unwrap_or(rest), |i| &rest[..i])
}

/// One step of an error path: an object key or an array index.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// The path as the problem document gives it: `robot.dh[1].alpha`. Keys made of letters,
/// digits and `_` (every field name of the API) are written after a `.`; any other key — one the
/// client sent, with a `.`, a `[`, a space, or empty — as a JSON string in brackets,
/// `task["a.b"]`, so that a path always names one place.
fn render(steps: &[Step]) -> String {
    let mut out = String::new();
    for step in steps {
        match step {
            Step::Index(i) => out.push_str(&format!("[{i}]")),
            Step::Key(k) if !k.is_empty() && k.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_') => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(k);
            }
            Step::Key(k) => {
                out.push('[');
                out.push_str(&serde_json::to_string(k).unwrap_or_default());
                out.push(']');
            }
        }
    }
    out
}

fn path_error(e: serde_path_to_error::Error<serde_json::Error>) -> ApiError {
    use serde_path_to_error::Segment;
    // serde_path_to_error marks a position it could not name (a key cut off by a syntax error)
    // as unknown: drop those, the path then names the enclosing field.
    let steps = e
        .path()
        .iter()
        .filter_map(|s| match s {
            Segment::Seq { index } => Some(Step::Index(*index)),
            Segment::Map { key } => Some(Step::Key(key.clone())),
            Segment::Enum { variant } => Some(Step::Key(variant.clone())),
            Segment::Unknown => None,
        })
        .collect();
    classify(steps, e.into_inner())
}

fn classify(mut steps: Vec<Step>, e: serde_json::Error) -> ApiError {
    let message = e.to_string();
    // serde names a missing or unknown field in the message, at the path of its parent object
    // (or already at the field itself).
    for prefix in ["unknown field `", "missing field `"] {
        if let Some(name) = message.strip_prefix(prefix).map(field_name) {
            let key = Step::Key(name.to_string());
            if steps.last() != Some(&key) {
                steps.push(key);
            }
        }
    }
    let path = render(&steps);
    match e.classify() {
        // A number beyond f64 (1e400) is a syntax error to serde_json, but a value error to
        // the client: the JSON is fine, the number is not.
        Category::Syntax if message.starts_with("number out of range") => ApiError::schema(path, message),
        // Inside the body, serde_json reports an array longer than a fixed-size one (a polygon
        // vertex [x, y, z]) as trailing characters: a shape error, not broken JSON.
        Category::Syntax if message.starts_with("trailing characters") && !path.is_empty() => {
            let at = message.trim_start_matches("trailing characters");
            ApiError::schema(path, format!("invalid length: the array has more elements than expected{at}"))
        }
        Category::Syntax | Category::Eof | Category::Io => ApiError::malformed_json(path, message),
        Category::Data => ApiError::schema(path, message),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        #[serde(default, deserialize_with = "opt_object")]
        inner: Option<Inner>,
        list: Option<Vec<[f64; 2]>>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        x: f64,
    }

    fn err(body: &str) -> (u16, String) {
        let e = parse_json::<Outer>(body.as_bytes()).unwrap_err();
        (e.status().as_u16(), e.problem().errors[0].path.clone())
    }

    #[test]
    fn paths_and_statuses() {
        assert_eq!(err(r#"{"inner": {"x": "a"}}"#), (422, "inner.x".into()));
        assert_eq!(err(r#"{"inner": {"y": 1}}"#), (422, "inner.y".into()));
        assert_eq!(err(r#"{"inner": {}}"#), (422, "inner.x".into()));
        assert_eq!(err(r#"{"list": [[1, 2], [3, true]]}"#), (422, "list[1][1]".into()));
        assert_eq!(err(r#"{"list": [[1, 2], [3, 1e400]]}"#), (422, "list[1][1]".into()));
        assert_eq!(err(r#"{"inner": {"x": 1}"#).0, 400);
        assert_eq!(err(r#"{} {}"#), (400, "".into()));
        assert_eq!(err(r#"[1]"#), (422, "".into()));
        assert_eq!(err(r#"[]"#), (422, "".into()));
        assert_eq!(err(r#"{"inner": [1]}"#), (422, "inner".into()));
    }

    #[test]
    fn keys_that_are_not_plain_names_are_bracketed() {
        assert_eq!(err(r#"{"a.b": 1}"#), (422, r#"["a.b"]"#.into()));
        assert_eq!(err(r#"{"inner": {"a.b": 1}}"#), (422, r#"inner["a.b"]"#.into()));
        assert_eq!(err(r#"{"inner": {"": 1}}"#), (422, r#"inner[""]"#.into()));
        assert_eq!(err(r#"{"inner": {"x[0]": 1}}"#), (422, r#"inner["x[0]"]"#.into()));
        assert_eq!(err(r#"{"inner": {"say \"hi\"": 1}}"#), (422, r#"inner["say \"hi\""]"#.into()));
        assert_eq!(render(&[Step::Key("list".into()), Step::Index(2), Step::Key("x_1".into())]), "list[2].x_1");
    }

    #[test]
    fn envelope_fields_are_taken_out_first() {
        let (o, taken) = parse_json_taking::<Outer>(br#"{"inner": {"x": 1}, "pace_ms": 5}"#, &["pace_ms"]).unwrap();
        assert_eq!(o.inner.unwrap().x, 1.0);
        assert_eq!(taken["pace_ms"], 5);
        let e = parse_json_taking::<Outer>(br#"{"inner": {"x": true}, "pace_ms": 5}"#, &["pace_ms"]).unwrap_err();
        assert_eq!((e.status().as_u16(), e.problem().errors[0].path.as_str()), (422, "inner.x"));
        let e = parse_json_taking::<Outer>(br#"{"pace": 5}"#, &["pace_ms"]).unwrap_err();
        assert_eq!(e.problem().errors[0].path, "pace");
        assert_eq!(parse_json_taking::<Outer>(br#"{"inner": "#, &[]).unwrap_err().status().as_u16(), 400);
        assert_eq!(parse_json_taking::<Outer>(br#"[]"#, &[]).unwrap_err().status().as_u16(), 422);
    }

    #[test]
    fn json_content_types() {
        assert!(is_json("application/json"));
        assert!(is_json("Application/JSON; charset=utf-8"));
        assert!(is_json("application/merge-patch+json"));
        assert!(!is_json("text/plain"));
        assert!(!is_json("application/x-www-form-urlencoded"));
    }
}
