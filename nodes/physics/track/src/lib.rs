//! Track description, road surface queries and lap distance
