fn main() {
    let dir = std::env::args().nth(1).unwrap_or_else(|| "/work/shared/reference/tyre".into());
    let r = rigsim_tyre::reference::check_reference(&dir).unwrap();
    println!("{r}");
}
