//! The lock that keeps two `reproduce` processes from building the same dataset or warm-up.

use std::sync::mpsc;

use monodepth_repro::data::io::{lock_exclusive, lock_path};

use super::scratch;

#[test]
fn a_second_lock_of_the_same_file_waits_until_the_first_is_released() {
    let dir = scratch("lock");
    let path = lock_path(&dir.join("mini-224x64-seed2021"));
    assert_eq!(path, dir.join(".mini-224x64-seed2021.lock"));
    let first = lock_exclusive(&path, || panic!("nothing holds the lock yet")).unwrap();
    let (waiting, waited) = mpsc::channel();
    let second = {
        let path = path.clone();
        std::thread::spawn(move || {
            let _lock = lock_exclusive(&path, || waiting.send(()).unwrap()).unwrap();
        })
    };
    waited.recv().expect("the second lock is told to wait");
    assert!(!second.is_finished(), "it cannot have the lock while the first holds it");
    drop(first);
    second.join().unwrap();
    let _again = lock_exclusive(&path, || panic!("both locks were released")).unwrap();
}
