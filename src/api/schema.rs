//! Schema-only types for the OpenAPI document: the fixed-length rows the request and response
//! types carry as Rust arrays (`[f64; 4]` rows of a transform, `[lower, upper]` pairs, `[x, y]`
//! vertices), described with their exact lengths so that clients and generated tests see the
//! shape the server checks.

use utoipa::openapi::schema::{ArrayBuilder, KnownFormat, ObjectBuilder, SchemaFormat, Type};
use utoipa::openapi::{RefOr, Schema};
use utoipa::{PartialSchema, ToSchema};

fn numbers(n: usize, description: &str) -> RefOr<Schema> {
    let number =
        ObjectBuilder::new().schema_type(Type::Number).format(Some(SchemaFormat::KnownFormat(KnownFormat::Double)));
    ArrayBuilder::new().items(number).min_items(Some(n)).max_items(Some(n)).description(Some(description)).into()
}

/// One row of a 4×4 homogeneous transform: four numbers.
pub struct TransformRow;

impl PartialSchema for TransformRow {
    fn schema() -> RefOr<Schema> {
        numbers(4, "One row of a 4×4 homogeneous transform (row-major; translation in mm).")
    }
}

impl ToSchema for TransformRow {}

/// `[lower, upper]` of one joint, rad.
pub struct JointLimitPair;

impl PartialSchema for JointLimitPair {
    fn schema() -> RefOr<Schema> {
        numbers(2, "`[lower, upper]` of one joint, rad, lower ≤ upper.")
    }
}

impl ToSchema for JointLimitPair {}

/// A polygon vertex `[x, y]`, mm.
pub struct Vertex;

impl PartialSchema for Vertex {
    fn schema() -> RefOr<Schema> {
        numbers(2, "A vertex `[x, y]`, mm.")
    }
}

impl ToSchema for Vertex {}

/// A direction or position `[x, y, z]`.
pub struct Vector3;

impl PartialSchema for Vector3 {
    fn schema() -> RefOr<Schema> {
        numbers(3, "`[x, y, z]`.")
    }
}

impl ToSchema for Vector3 {}
