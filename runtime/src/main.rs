fn main() {
    println!("boxfish");
}
