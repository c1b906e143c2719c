//! Tests of the generators against their own rules.

mod crowds;
mod storefront;
