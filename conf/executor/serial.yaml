# Algorithm 1's shards one after another in this process (the default).
name: serial
