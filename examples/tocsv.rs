fn main() {
    let a: Vec<String> = std::env::args().collect();
    let r = towerwse::io::Record::read(std::path::Path::new(&a[1])).unwrap();
    towerwse::io::write_csv(&r, std::path::Path::new(&a[2])).unwrap();
}
